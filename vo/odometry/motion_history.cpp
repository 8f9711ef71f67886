#include "vo/odometry/motion_history.hpp"

#include <algorithm>

namespace kuupvo::vo {

namespace {
/// Weight of the newest frame in the running mean of the per-frame translation.
constexpr double kSpeedSmoothing = 0.3;
}  // namespace

void MotionHistory::accept(const Pose& T_w_c, std::uint64_t sequence, bool measured_translation) {
    const std::uint64_t frames = std::max<std::uint64_t>(1, sequence - last_good_sequence_);
    const Pose step = last_good_T_w_c_.inverse() * T_w_c;
    const double per_frame = step.translation().norm() / static_cast<double>(frames);
    if (measured_translation)
        mean_step_ = mean_step_ == 0 ? per_frame : (1 - kSpeedSmoothing) * mean_step_ + kSpeedSmoothing * per_frame;
    velocity_ = frames == 1 ? step : Pose::interpolate(Pose(), step, 1.0 / static_cast<double>(frames));
    last_good_T_w_c_ = T_w_c;
    last_good_sequence_ = sequence;
}

Pose MotionHistory::predicted(std::uint64_t sequence) const {
    Pose predicted = last_good_T_w_c_;
    for (std::uint64_t n = last_good_sequence_; n < sequence; ++n) predicted = predicted * velocity_;
    return predicted;
}

double feature_share_at_load_level(int level, int max_level) {
    return max_level > 0 ? 1.0 - 0.5 * std::clamp(level, 0, max_level) / max_level : 1.0;
}

double pose_quality(int inliers, int matches, int min_inliers) {
    if (matches <= 0) return 0;
    const double share = static_cast<double>(inliers) / matches;
    const double support = std::min(1.0, inliers / (2.0 * min_inliers));
    return std::clamp(share * support, 0.0, 1.0);
}

void complete_frame_result(Odometry& odometry, std::uint32_t resets, const Map& map, int min_inliers) {
    odometry.reset_counter = resets;
    if (odometry.has_pose) odometry.quality = pose_quality(odometry.inliers, odometry.matches, min_inliers);
    if (odometry.keyframe && !map.keyframes().empty())
        map.points_in_camera(map.keyframes().back().id, odometry.keyframe_points_c);
}

}  // namespace kuupvo::vo
