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

/// How frames are associated (vo/odometry/odometries.hpp).
enum class TrackingMode { keyframe_matching, feature_tracks };

inline constexpr std::array<config::Name<TrackingMode>, 2> kTrackingModeNames{{
    {"keyframe_matching", TrackingMode::keyframe_matching},
    {"feature_tracks", TrackingMode::feature_tracks},
}};

/// The "vo.tracking" block: how the pipeline associates frames.
struct TrackingConfig {
    /// keyframe_matching: descriptors matched against the reference keyframe (large motion between frames, e.g.
    /// KITTI); feature_tracks: features followed frame to frame and triangulated once their baseline suffices
    /// (a slow rover; the only mode for the klt front-end).
    TrackingMode mode = TrackingMode::feature_tracks;
};

template <class V>
void describe(V& v, TrackingConfig& c) {
    v.choice("mode", c.mode, kTrackingModeNames);
}

struct PipelineConfig {
    PreprocessConfig preprocess;
    UndistortConfig undistort;
    FeaturesConfig features;
    MatchingConfig matching;
    MotionConfig motion;
    KeyframeConfig keyframe;
    BundleAdjustmentConfig ba;
    TrackingConfig tracking;
    ScaleConfig scale;  ///< used beside the pipeline, by vo::ScaleEstimator (vo/scale/)
};

template <class V>
void describe(V& v, PipelineConfig& c) {
    v.section("preprocess", c.preprocess);
    v.section("undistort", c.undistort);
    v.section("features", c.features);
    v.section("matching", c.matching);
    v.section("motion", c.motion);
    v.section("keyframe", c.keyframe);
    v.section("ba", c.ba);
    v.section("tracking", c.tracking);
    v.section("scale", c.scale);
}

}  // namespace kuupvo::vo
