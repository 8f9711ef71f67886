#pragma once
// Wheel odometry recorded beside a dataset, for replay: `wheel_odometry.txt` in the dataset's folder (kuupvo-synth
// writes one). The text format, for recordings of the rover too:
//
//   # comment lines and blank lines are ignored
//   <timestamp [s]> <distance [m]>
//
// one reading per line, fields separated by spaces, tabs or commas; the timestamp on the frames' clock (the one
// times.txt uses) and strictly increasing; the distance is the rover centre's cumulative path length from the
// encoders (the mean of the left and right wheels, so an in-place turn adds nothing). Readings need not be one per
// frame: the scale estimator interpolates between them.
#include <filesystem>
#include <optional>
#include <vector>

#include "common/result.hpp"
#include "common/wheel_odometry.hpp"

namespace kuupvo::capture {

inline constexpr const char* kWheelOdometryFileName = "wheel_odometry.txt";

/// The dataset's wheel-odometry file, when `dataset` is a folder that has one.
std::optional<std::filesystem::path> find_wheel_odometry(const std::filesystem::path& dataset);

/// Reads a wheel-odometry file; any line that does not parse, a time that does not increase, a distance that is
/// not finite or an empty file is an error naming the file and the line.
Result<std::vector<WheelOdometrySample>> read_wheel_odometry_file(const std::filesystem::path& file);

}  // namespace kuupvo::capture
