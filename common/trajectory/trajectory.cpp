#include "common/trajectory/trajectory.hpp"

#include <string>

#include "common/log.hpp"

namespace kuupvo {

std::vector<Eigen::Vector3d> Trajectory::positions() const {
    std::vector<Eigen::Vector3d> out;
    out.reserve(poses.size());
    for (const Pose& T_w_b : poses) out.push_back(T_w_b.translation());
    return out;
}

double Trajectory::path_length() const {
    double length = 0;
    for (std::size_t i = 1; i < poses.size(); ++i)
        length += (poses[i].translation() - poses[i - 1].translation()).norm();
    return length;
}

double Trajectory::duration_s() const { return stamps.empty() ? 0.0 : seconds_between(stamps.back(), stamps.front()); }

Status validate(const Trajectory& trajectory, const std::string& name) {
    if (trajectory.empty()) return make_error(name + ": trajectory has no poses");
    if (trajectory.has_stamps() && trajectory.stamps.size() != trajectory.poses.size())
        return make_error(
            log::str(name, ": ", trajectory.stamps.size(), " stamps for ", trajectory.poses.size(), " poses"));
    for (std::size_t i = 1; i < trajectory.stamps.size(); ++i)
        if (trajectory.stamps[i] < trajectory.stamps[i - 1])
            return make_error(log::str(name, ": stamp of pose ", i, " (", trajectory.stamps[i].ns,
                                       " ns) is before the one of pose ", i - 1, " (", trajectory.stamps[i - 1].ns,
                                       " ns)"));
    return {};
}

}  // namespace kuupvo
