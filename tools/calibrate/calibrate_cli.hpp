#pragma once
// The command line of kuupvo-calibrate, and the whole run behind it (input, detection, calibration, outputs) as
// one function, so the tests drive exactly what the tool does.
#include <string>
#include <vector>

#include "common/result.hpp"
#include "tools/calibrate/calibration.hpp"
#include "tools/calibrate/report.hpp"
#include "vo/calibration/calibration_board.hpp"

namespace kuupvo::calibrate {

struct CalibrateOptions {
    std::string input;    ///< folder of images or video file
    std::string out_dir;  ///< where camera.json and the report go
    vo::BoardSpec board;
    CalibrationSettings settings;
    int every = 10;                 ///< video: use every n-th frame
    double undistort_fov_deg = -1;  ///< undistorted sample's horizontal field of view [deg]; < 0: by the model
    bool help = false;
};

Result<CalibrateOptions> parse_arguments(const std::vector<std::string>& arguments);
std::string usage();

struct CalibrationRun {
    Calibration calibration;
    Coverage coverage;
    CalibrationInputs inputs;
};

/// Reads the input, finds the board in each image, calibrates and writes the outputs. Errors name the cause: an
/// input that cannot be read, images of different sizes, no board in any image, too few usable views, a failed
/// solve.
Result<CalibrationRun> run_calibration(const CalibrateOptions& options);

}  // namespace kuupvo::calibrate
