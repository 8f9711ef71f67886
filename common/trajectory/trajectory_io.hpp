#pragma once
// Reading and writing trajectories in the three formats the field uses. These are also the project's ground-truth
// readers for the datasets (KITTI poses.txt, TUM groundtruth.txt, EuRoC state_groundtruth_estimate0/data.csv).
//
//   TUM    one pose per line: `t tx ty tz qx qy qz qw` (t in seconds, quaternion Hamilton x y z w), '#' comments
//   KITTI  one pose per line: the 12 numbers of the 3x4 matrix [R|t] row by row; no times, or one time [s] per line
//          in a separate times file (KITTI's times.txt)
//   EuRoC  csv, one pose per line: `t[ns], px, py, pz, qw, qx, qy, qz` followed by nothing (8 columns) or by the
//          velocity and bias columns of state_groundtruth_estimate0 (17 columns); '#' header lines
//
// Readers are strict: a file with no pose, a line with another column count, a number that does not parse or is
// not finite, a quaternion far from unit length, a rotation block far from a rotation, or a time earlier than the
// line before is an error naming file:line. Equal consecutive times are kept (real ground-truth files hold a few),
// as evo keeps them.
#include <optional>
#include <string>
#include <string_view>

#include "common/result.hpp"
#include "common/trajectory/trajectory.hpp"

namespace kuupvo {

enum class TrajectoryFormat { tum, kitti, euroc };

/// "tum", "kitti" or "euroc".
std::string_view format_name(TrajectoryFormat format);
std::optional<TrajectoryFormat> parse_format(std::string_view name);

Result<Trajectory> read_tum(const std::string& file);
/// `times_file` empty: no stamps (poses pair by index only).
Result<Trajectory> read_kitti(const std::string& poses_file, const std::string& times_file = "");
Result<Trajectory> read_euroc_csv(const std::string& file);
/// Reads with the reader for `format`; for KITTI without a times file.
Result<Trajectory> read_trajectory(const std::string& file, TrajectoryFormat format);

/// Writers print enough digits to read the same numbers back (9 decimals for seconds, 17 significant digits for
/// values). TUM and EuRoC need stamps.
Status write_tum(const std::string& file, const Trajectory& trajectory);
/// `times_file` empty: only the poses file is written.
Status write_kitti(const std::string& poses_file, const Trajectory& trajectory, const std::string& times_file = "");
/// Writes the 8-column pose part.
Status write_euroc_csv(const std::string& file, const Trajectory& trajectory);

/// What the writers print, piece by piece, for a file written as poses come: the header lines a file of `format`
/// starts with (none for KITTI), and one pose's line (KITTI's has no stamp), newlines included.
std::string_view trajectory_header(TrajectoryFormat format);
std::string trajectory_line(TrajectoryFormat format, Timestamp stamp, const Pose& T_w_b);

}  // namespace kuupvo
