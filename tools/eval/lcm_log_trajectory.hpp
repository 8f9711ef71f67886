#pragma once
// A recorded VO_POSE LCM log (lcm-logger's format, as kuupvo-record writes vo.lcmlog) read as a trajectory, so that
// kuupvo-eval compares a replay with what the rover published live.
#include <string>

#include "common/result.hpp"
#include "common/trajectory/trajectory.hpp"

namespace kuupvo::eval {

/// Whether `file` is to be read as an LCM log: its name ends in .lcmlog.
bool is_lcm_log(const std::string& file);

/// The kuupvo.pose_t messages on `channel` that carry a pose (tracking, or lost with the last pose carried over),
/// T_w_c stamped with their capture times. Fails when the log cannot be read or has no such message.
Result<Trajectory> read_pose_log(const std::string& file, const std::string& channel = "VO_POSE");

}  // namespace kuupvo::eval
