#pragma once
// The "vo" block: the configuration of every stage of vo::Pipeline.
#include <array>

#include "common/config/schema.hpp"
#include "vo/camera/undistorter.hpp"
#include "vo/features/features_config.hpp"
#include "vo/keyframe/keyframe_policy.hpp"
#include "vo/map/local_bundle_adjustment.hpp"
#include "vo/matching/matching_config.hpp"
#include "vo/motion/motion_config.hpp"
#include "vo/preprocess/preprocessor.hpp"
#include "vo/scale/scale_config.hpp"

namespace kuupvo::vo {

/// How frames are associated (vo/odometry/association.hpp).
enum class TrackingMode { keyframe_matching, feature_tracks };

inline constexpr std::array<config::Name<TrackingMode>, 2> kTrackingModeNames{{
    {"keyframe_matching", TrackingMode::keyframe_matching},
    {"feature_tracks", TrackingMode::feature_tracks},
}};

/// The "vo.tracking" block: how frames are associated (vo/odometry/association.hpp); its meaning is in
/// describe() below.
struct TrackingConfig {
    TrackingMode mode = TrackingMode::feature_tracks;
};

template <class V>
void describe(V& v, TrackingConfig& c) {
    v.choice("mode", c.mode, kTrackingModeNames,
             config::Doc("`feature_tracks`: features followed from frame to frame (KLT flow, or descriptor matching, "
                         "guided around the predicted pixel first) and triangulated as soon as the rays from the first "
                         "keyframe that saw them are wide enough apart: for the slow rover, and the only mode for "
                         "`klt`. `keyframe_matching`: each frame's descriptors matched against the reference "
                         "keyframe's: for large motion between frames, as KITTI's 1.2 m per frame "
                         "(`config/kitti.json`)"));
}

/// The "vo" block; each block's paragraph is in describe() below.
struct PipelineConfig {
    PreprocessConfig preprocess;
    UndistortConfig undistort;
    FeaturesConfig features;
    MatchingConfig matching;
    MotionConfig motion;
    KeyframeConfig keyframe;
    BundleAdjustmentConfig ba;
    TrackingConfig tracking;
    ScaleConfig scale;  ///< the metric scale, the pipeline's last stage (vo/scale/)
};

template <class V>
void describe(V& v, PipelineConfig& c) {
    v.section("preprocess", c.preprocess,
              config::Doc("Each camera image before feature detection: converted to grey, then either resampled into "
                          "the virtual pinhole of `vo.undistort` or kept in the camera's own projection, downscaled, "
                          "and optionally equalised (CLAHE) for dark scenes."));
    v.section("undistort", c.undistort,
              config::Doc("The virtual pinhole that `vo.preprocess.undistort` resamples each image into (through remap "
                          "tables built once); the pipeline then works in its intrinsics. Unused while "
                          "`vo.preprocess.undistort` is off."));
    v.section("features", c.features,
              config::Doc("The feature front-end: which detector (with its descriptor, or the KLT tracker) finds the "
                          "features of each frame, how many, and how they are spread over the image. Only the block of "
                          "the chosen `type` is used (`orb.*` serves `cuda_orb` too)."));
    v.section("matching", c.matching,
              config::Doc("Descriptor matching, for the front-ends that describe their features (all but `klt`): how "
                          "nearest neighbours are found and filtered, and the window of guided matching around a map "
                          "point's predicted position."));
    v.section("motion", c.motion,
              config::Doc("The motion estimators: the two-view initialisation (`init`), tracking against the map "
                          "(`pnp`), the checks on every new point (`triangulation`) and the rotation-only model that "
                          "tells an in-place turn from motion with a baseline (`rotation`). Pixel thresholds are "
                          "turned into angles with the camera's focal length, as every estimator works on unit bearing "
                          "vectors."));
    v.section("keyframe", c.keyframe,
              config::Doc("When a frame becomes the new reference keyframe, and when it starts a new sequence instead: "
                          "the thesis's keyframe rules, two rules on the PnP inliers (`below_inliers`, "
                          "`below_peak_share`) and 'firewall' resets. A firewall reset drops the map and starts again "
                          "from the last good pose; `reset_counter` counts them."));
    v.section("ba", c.ba,
              config::Doc("Local bundle adjustment (Levenberg-Marquardt with the points eliminated, "
                          "vo/map/local_bundle_adjustment.cpp) over the sliding window of recent keyframes, at each "
                          "keyframe."));
    v.section("tracking", c.tracking,
              config::Doc("How frames are associated: each frame matched against the reference keyframe, or features "
                          "followed from frame to frame."));
    v.section("scale", c.scale,
              config::Doc("Metric scale, the pipeline's last stage (`vo/scale/`): at every keyframe the ground plane "
                          "under the camera (a RANSAC plane fit on the keyframe's triangulated points seen below the "
                          "horizon, its normal near the mount's \"up\") against the known camera height, and the wheel "
                          "distance since an earlier keyframe against the VO's distance. Each source's measurements "
                          "over the last `vo.scale.fusion.window_keyframes` keyframes, and any younger than "
                          "`vo.scale.fusion.window_s`, give a robust mean (outliers beyond "
                          "`vo.scale.fusion.outlier_mads` median absolute deviations rejected) and an uncertainty; the "
                          "two are fused by inverse variance. In-place turns make no keyframes, so the last scale "
                          "holds through them; after a firewall reset the measurements start afresh. The trajectory "
                          "(`--trajectory`, `VO_POSE`) integrates the VO's motion frame by frame at the scale of the "
                          "moment (a pose that moved before the first measurement waits for it: "
                          "`vo.scale.first_scale_wait_s`), and `scale_is_metric` in `kuupvo.pose_t` turns on once the "
                          "fused relative uncertainty is below `vo.scale.fusion.metric_below`. Slip is the share of "
                          "the wheels' travel over `vo.scale.slip.window_s` that vision did not see (`kuupvo.slip_t` "
                          "on `lcm.channels.slip`); keyframe pairs in a slip episode give no wheel scale."));
}

}  // namespace kuupvo::vo
