#include "tools/eval/lcm_log_trajectory.hpp"

#include <lcm/lcm-cpp.hpp>

#include <kuupvo/pose_t.hpp>

namespace kuupvo::eval {

bool is_lcm_log(const std::string& file) {
    const std::string suffix = ".lcmlog";
    return file.size() > suffix.size() && file.compare(file.size() - suffix.size(), suffix.size(), suffix) == 0;
}

Result<Trajectory> read_pose_log(const std::string& file, const std::string& channel) {
    lcm::LogFile log(file, "r");
    if (!log.good()) return make_error(file + ": cannot read this LCM log");
    Trajectory trajectory;
    while (const lcm::LogEvent* event = log.readNextEvent()) {
        if (event->channel != channel) continue;
        kuupvo::pose_t pose{};
        if (pose.decode(event->data, 0, event->datalen) != event->datalen) continue;
        if (pose.tracking_state == kuupvo::pose_t::STATE_INITIALISING) continue;
        const Eigen::Quaterniond rotation(pose.orientation[0], pose.orientation[1], pose.orientation[2],
                                          pose.orientation[3]);
        trajectory.poses.emplace_back(rotation, Eigen::Vector3d(pose.position[0], pose.position[1], pose.position[2]));
        trajectory.stamps.push_back(Timestamp{pose.capture_time_us * 1000});
    }
    if (trajectory.poses.empty()) return make_error(file + ": no " + channel + " message with a pose");
    return trajectory;
}

}  // namespace kuupvo::eval
