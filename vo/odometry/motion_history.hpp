#pragma once
// What the pipeline keeps of the motion so far, and small rules of its own: the constant-velocity
// prediction, the recent speed that sets the scale after a firewall reset, the share of the feature budget a
// load-shedding level leaves, the quality figure of a pose, and what every frame's result gets at its end.
#include <cstdint>

#include "common/pose.hpp"
#include "vo/map/map.hpp"
#include "vo/pipeline.hpp"

namespace kuupvo::vo {

class MotionHistory {
public:
    /// A pose was estimated for frame `sequence`. `measured_translation` is false for a rotation-only estimate,
    /// whose zero translation must not lower the recent speed.
    void accept(const Pose& T_w_c, std::uint64_t sequence, bool measured_translation = true);
    /// A pose without a measured translation before the map exists (the orientation of a turn in place): it is
    /// the last good pose from now on, and neither the velocity nor the recent speed takes a step from it.
    void hold(const Pose& T_w_c, std::uint64_t sequence) {
        last_good_T_w_c_ = T_w_c;
        last_good_sequence_ = sequence;
    }
    /// The bundle adjustment moved the newest pose.
    void correct(const Pose& T_w_c) { last_good_T_w_c_ = T_w_c; }
    /// Constant velocity from the last good pose over the frames since (more than one after lost frames).
    Pose predicted(std::uint64_t sequence) const;
    /// Forgets the velocity (a firewall reset); the last good pose and the speed stay.
    void stop() { velocity_ = Pose(); }
    /// The world's origin is frame `sequence`.
    void start_at(std::uint64_t sequence) { last_good_sequence_ = sequence; }

    const Pose& last_good_T_w_c() const { return last_good_T_w_c_; }
    std::uint64_t last_good_sequence() const { return last_good_sequence_; }
    /// T_prev_cur of the last tracked step, per frame.
    const Pose& velocity() const { return velocity_; }
    /// Length of a two-view baseline over `frames` frames at the recent speed: 1 before any speed is known.
    double baseline_over(double frames) const { return mean_step_ > 0 ? mean_step_ * frames : 1.0; }

private:
    Pose last_good_T_w_c_;  // identity before the first pose
    std::uint64_t last_good_sequence_ = 0;
    Pose velocity_;
    double mean_step_ = 0;  // smoothed translation per frame [map units], 0 before any
};

/// Share of vo.features.max_features that load-shedding `level` (0..max_level) leaves: all of it down to half.
double feature_share_at_load_level(int level, int max_level);

/// 0..1: the inlier share, scaled down while there are fewer than twice `min_inliers` inliers.
double pose_quality(int inliers, int matches, int min_inliers);

/// The end of every frame's result: the reset counter, the quality of a pose (pose_quality with the PnP's
/// `min_inliers`) and, for a keyframe, the newest keyframe's map points in its camera frame.
void complete_frame_result(Odometry& odometry, std::uint32_t resets, const Map& map, int min_inliers);

}  // namespace kuupvo::vo
