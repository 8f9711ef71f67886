#pragma once
// Metric scale for the monocular VO (vo.scale), fused from two sources over a sliding window of keyframes (the
// newest vo.scale.fusion.window_keyframes, and any younger than window_s):
//   camera height  at every keyframe, the ground plane under the camera (ground_plane.hpp) against the known
//                  mounting height: needs no other sensor;
//   wheels         at every keyframe, the wheel distance since an earlier keyframe against the VO's distance,
//                  leaving out pairs that turned (the camera swings around the turning centre) or slipped.
// Each source's window gives a robust mean and its uncertainty; the two are fused by inverse variance, unless
// they disagree by more than vo.scale.fusion.disagreement_sigmas of their combined uncertainty: then one of them
// is wrong (a wheel unit or radius, a camera height), the camera height alone is used, the episode is logged with
// both values and counted, and the scale is not called metric until they agree again. Between
// keyframes (and through in-place turns, which make none) the last scale holds. Once the fused uncertainty is
// small enough, scale_is_metric turns on.
//
// The metric trajectory integrates the VO's motion frame by frame at the scale of the moment, so a VO scale that
// drifts slowly is followed without rewriting the past. Before the first measurement there is no scale of the
// moment: a pose that has moved from the origin is withheld (awaiting_scale) and its motion is kept, to be taken at
// the first scale that comes, so that the trajectory never starts in VO units and then jumps to metres. After
// vo.scale.first_scale_wait_s without one (no ground in view, no wheel odometry), poses go out at 1 m per VO unit,
// never called metric, and the first measurement applies from then on. Slip (slip_detector.hpp) compares the metric
// motion with the wheels.
//
// Pure (DESIGN.md): the daemon feeds it wheel readings and the pipeline's odometry, one thread, no clock.
//
//     vo::ScaleEstimator scale(config.vo.scale);
//     scale.add_wheel(sample);                        // whenever a reading arrives, before the frame it covers
//     const vo::MetricOdometry& m = scale.update(pipeline.process(frame));
#include <cstdint>
#include <deque>
#include <limits>
#include <optional>

#include "common/pose.hpp"
#include "common/wheel_odometry.hpp"
#include "vo/pipeline.hpp"
#include "vo/scale/ground_plane.hpp"
#include "vo/scale/metric_odometry.hpp"
#include "vo/scale/robust_estimate.hpp"
#include "vo/scale/scale_config.hpp"
#include "vo/scale/slip_detector.hpp"
#include "vo/scale/wheel_distance.hpp"

namespace kuupvo::vo {

class ScaleEstimator {
public:
    explicit ScaleEstimator(const ScaleConfig& config);

    /// A wheel reading; false (left out, counted) when it is not finite or inconsistent with the newest one taken
    /// (wheel_distance.hpp: older, going backwards, beyond the top speed).
    bool add_wheel(const WheelOdometrySample& sample);
    /// The metric version of the VO's output for one frame. Call it for every processed frame, in order.
    const MetricOdometry& update(const Odometry& odometry);

    const MetricOdometry& last() const { return out_; }
    const ScaleConfig& config() const { return config_; }
    std::uint64_t rejected_wheel_samples() const { return wheels_.rejected(); }
    bool has_wheel_data() const { return !wheels_.empty(); }

private:
    struct KeyframeRecord {
        Timestamp time;
        Pose T_w_c;                        // VO units
        std::optional<double> wheel_m;     // wheel distance then
        std::uint64_t wheel_epoch = 0;     // of the wheel history: distances of different epochs do not compare
        bool slip_since_previous = false;  // a slip episode was on between the previous keyframe and this one
    };
    void start_over();
    void measure_at_keyframe(const Odometry& odometry);
    void measure_wheels(const KeyframeRecord& newest);
    void fuse();
    /// Whether the wheel scale agrees with the camera height's (both have measurements), and the episode's log.
    bool wheels_agree_with_height(const RobustEstimate& height, const RobustEstimate& wheels);
    void integrate(const Odometry& odometry);

    ScaleConfig config_;
    GroundPlaneFitter ground_;
    WheelDistanceHistory wheels_;
    SlipDetector slip_;

    struct Measurement {
        Timestamp time;  // of its keyframe
        double value;
    };
    /// Drops the oldest measurements beyond vo.scale.fusion's window (keyframes and seconds) before `newest`.
    void keep_window(std::deque<Measurement>& measurements, Timestamp newest) const;

    std::deque<Measurement> ground_heights_;  // camera height [VO units per metre of it], one per keyframe with a
                                              // ground plane: averaged before it is inverted, as 1/h is biased
                                              // where h is noisy
    std::deque<Measurement> wheel_scales_;    // m per VO unit, one per usable keyframe pair
    std::deque<KeyframeRecord> keyframes_;
    std::optional<std::uint32_t> reset_counter_;
    bool slip_since_keyframe_ = false;

    std::optional<double> scale_;             // m per VO unit, once any source gave one
    std::optional<Timestamp> last_measured_;  // the newest keyframe that added a measurement
    double relative_sigma_ = std::numeric_limits<double>::infinity();
    bool sources_disagree_ = false;
    std::optional<Eigen::Vector3d> last_vo_position_;              // of the last frame with a pose
    Eigen::Vector3d metric_position_ = Eigen::Vector3d::Zero();    // committed at known scales
    Eigen::Vector3d pending_vo_motion_ = Eigen::Vector3d::Zero();  // VO motion before any scale was known
    std::optional<Timestamp> awaiting_since_;                      // the first pose withheld for want of a scale
    MetricOdometry out_;
};

}  // namespace kuupvo::vo
