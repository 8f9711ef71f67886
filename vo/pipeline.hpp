#pragma once
// vo::Pipeline: the monocular VO, one call per frame. A pure library (DESIGN.md): no clocks of its own, threads,
// sockets or files inside; the caller passes the clock for the per-stage times.
//
//     auto pipeline = vo::Pipeline::create(calibration, config.vo, clock);   // once
//     (*pipeline)->add_wheel(reading);                                       // as wheel readings arrive
//     const vo::Odometry& odo = (*pipeline)->process(frame);                  // per frame
//
// A caller with a deadline per frame (the daemon, live or at realtime pace) defers the bundle adjustment:
//     (*pipeline)->defer_map_refinement(true);                               // once
//     const vo::Odometry& odo = (*pipeline)->process(frame);  ... publish output_pose(odo) ...
//     (*pipeline)->refine_map();   // the new keyframe's bundle adjustment, after its pose is out; its time is
//                                  // added to odo.times
//
// Poses are T_w_c: camera -> world, where the world is the camera frame of the first frame, for the whole run. Until
// the map initialises (parallax), each frame's orientation is estimated against the initialisation's reference
// (state orientation_only); the map then starts from the reference's pose. After a firewall reset the pose continues
// from the last good pose (no jump to the origin) and reset_counter increments. With vo.scale
// on, the metric scale is the pipeline's last stage: Odometry::metric holds the metric pose, the scale and slip.
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "common/camera_calibration.hpp"
#include "common/clock.hpp"
#include "common/frame.hpp"
#include "common/pose.hpp"
#include "common/result.hpp"
#include "common/wheel_odometry.hpp"
#include "vo/keyframe/keyframe_policy.hpp"
#include "vo/pipeline_config.hpp"
#include "vo/scale/metric_odometry.hpp"

namespace kuupvo::vo {

enum class TrackingState {
    initialising,      ///< no pose yet: waiting for enough parallax to initialise the map
    tracking,          ///< the pose was estimated from this frame
    lost,              ///< this frame could not be tracked; the pose is the last good one, carried over
    orientation_only,  ///< no map yet, but the orientation was estimated from this frame (a turn in place): the
                       ///< position is the last known one, the translation since it is not yet known
};

std::string_view state_name(TrackingState state);

/// The pipeline's stages, in the order a frame passes them; total is the whole frame.
enum class Stage {
    preprocess,  ///< undistortion, greyscale, scaling
    features,    ///< detection and description, or KLT tracking plus replenishing corners
    matching,    ///< association with the reference (descriptor matching; for tracks, matching describing ones)
    motion,      ///< initialisation / PnP / rotation-only estimate, triangulation, the bundle adjustment, the scale
    total,
};
inline constexpr std::size_t kStageCount = 5;
inline constexpr std::array<Stage, kStageCount> kStages{Stage::preprocess, Stage::features, Stage::matching,
                                                        Stage::motion, Stage::total};
/// "preprocess", "features", "matching", "motion", "total": the names in summaries and reports.
std::string_view stage_name(Stage stage);

/// Milliseconds spent in each stage for one frame, measured with the caller's clock.
struct StageTimes {
    std::array<double, kStageCount> ms{};
    double& operator[](Stage stage) { return ms[static_cast<std::size_t>(stage)]; }
    double operator[](Stage stage) const { return ms[static_cast<std::size_t>(stage)]; }
};

/// What became of a feature of the frame (vo/annotation/ draws each in its own colour).
enum class PointStatus : std::uint8_t {
    inlier,   ///< a correspondence PnP kept for this frame's pose
    outlier,  ///< a correspondence PnP rejected
    mapped,   ///< has a map point that no PnP judged this frame (initialisation, a turn, a lost frame)
    tracked,  ///< continued from an earlier frame, without a map point
    fresh,    ///< first seen in this frame
};

/// A feature of the frame as the operator's view shows it, in the preprocessed image's pixels.
struct FramePoint {
    float x = 0, y = 0;
    /// Its move into this frame [px]: from the last frame (feature tracks) or from the reference keyframe
    /// (keyframe matching); zero when it is fresh.
    float flow_x = 0, flow_y = 0;
    PointStatus status = PointStatus::fresh;
};

/// The frame as the pipeline saw it, for the annotated view. `image` is the preprocessed image (grey, the size the
/// pipeline worked at); it shares the pipeline's buffer, so it holds only until the next process(): clone it to keep
/// it. Empty (no image, no points) when the frame left the pipeline through an error.
struct FrameView {
    cv::Mat image;
    std::vector<FramePoint> points;
};

struct Odometry {
    Timestamp capture_time;
    std::uint64_t sequence = 0;
    TrackingState state = TrackingState::initialising;
    bool has_pose = false;       ///< false while initialising; orientation_only has one (its position is not measured)
    Pose T_w_c;                  ///< camera -> world [VO units]
    bool rotation_only = false;  ///< the motion since the keyframe had too little parallax: rotation estimated only
    bool keyframe = false;       ///< this frame became a keyframe
    KeyframeRule keyframe_rule = KeyframeRule::none;  ///< the rule that made it one (or the firewall that reset)
    std::uint32_t reset_counter = 0;                  ///< firewall resets since start
    int features = 0;                                 ///< features in this frame
    int matches = 0;                                  ///< correspondences to the map / keyframe
    int inliers = 0;                                  ///< of those, inliers of the pose
    double quality = 0;                               ///< 0..1: inlier share, scaled down when there are few inliers
    /// On a keyframe: the map points it observes, in its camera frame [VO units], after its bundle adjustment
    /// (before it, when deferred); the camera-height scale fits the ground to them. Empty on other frames.
    std::vector<Eigen::Vector3d> keyframe_points_c;
    /// The metric scale stage's result (vo.scale.enabled): the metric pose, the scale and slip.
    std::optional<MetricOdometry> metric;
    StageTimes times;
    FrameView view;
};

/// The pose of a frame as it goes out: metric when the scale stage runs, and then withheld (has_pose false, state
/// initialising) while the scale awaits its first measurement.
struct OutputPose {
    TrackingState state = TrackingState::initialising;
    bool has_pose = false;
    Pose T_w_c;
    bool scale_is_metric = false;
};
OutputPose output_pose(const Odometry& odometry);

class Pipeline {
public:
    /// Fails when the calibration or the config cannot be used (e.g. a front-end this build lacks). `clock` times
    /// the stages and must outlive the pipeline.
    static Result<std::unique_ptr<Pipeline>> create(const CameraCalibration& calibration, const PipelineConfig& config,
                                                    Clock& clock);
    virtual ~Pipeline() = default;

    /// Processes one frame (8-bit grey or BGR of the calibration's size). Never throws; a frame that cannot be used
    /// gives state lost (or initialising) with the reason in last_error().
    virtual const Odometry& process(const Frame& frame) = 0;

    /// A wheel reading for the scale stage, before the frames it covers; false (left out, counted) when it is
    /// older than the last or not finite, or when vo.scale is off.
    virtual bool add_wheel(const WheelOdometrySample& sample) = 0;

    /// Deferred: a new keyframe's local bundle adjustment (vo.ba) waits for refine_map(), so that the keyframe's
    /// pose, the one tracking gave it, can go out first, and the adjustment runs in the time before the next frame.
    /// Not deferred (the default): process() runs it, and the keyframe's pose and points are the adjusted ones.
    virtual void defer_map_refinement(bool deferred) = 0;

    /// Deferred: the bundle adjustment of the keyframe the last process() made, and what follows from it (its
    /// adjusted pose carried into the motion model, the points it removed forgotten); its time is added to the
    /// last frame's motion and total times. process() runs it first when it is still pending, so the poses do not
    /// depend on whether, or when, this is called. True when an adjustment ran; an error when it failed (the map
    /// then stays as it was). Not deferred: nothing is ever pending.
    virtual Result<bool> refine_map() = 0;

    /// A firewall reset requested from outside (e.g. the camera was lost and came back): the map is dropped and
    /// tracking starts again from the last good pose.
    virtual void reset() = 0;

    /// Load shedding by the daemon's budgeted loop: level 0 (full quality) to max_level (> 0) keeps from all of
    /// vo.features.max_features down to half of it, which shortens description, matching and motion estimation.
    virtual void set_load_level(int level, int max_level) = 0;

    /// Why the last frame was not tracked; empty when it was.
    virtual const std::string& last_error() const = 0;
};

}  // namespace kuupvo::vo
