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

/// The "vo.tracking" block: rules of the pipeline itself, beside the keyframe policy's.
struct TrackingConfig {
    /// keyframe_matching: descriptors matched against the reference keyframe (large motion between frames, e.g.
    /// KITTI); feature_tracks: features followed frame to frame and triangulated once their baseline suffices
    /// (a slow rover; the only mode for the klt front-end).
    TrackingMode mode = TrackingMode::feature_tracks;
    /// A tracked frame with fewer PnP inliers than this becomes a keyframe (reported as the match_ratio rule), so
    /// that new points are triangulated before the map runs out under fast motion, [0, 100000]; 0 disables it.
    int keyframe_below_inliers = 100;
    /// feature_tracks: a tracked frame whose PnP inliers fell below this share of the most any frame had since the
    /// last keyframe becomes a keyframe (reported as the match_ratio rule), [0, 1]; 0 disables it. The thesis's
    /// median pixel distance misses the moment on a slow forward drive: the tracks that moved far leave the image,
    /// and the median over the ones left stays low while the map thins out.
    double keyframe_below_peak_share = 0.4;
};

template <class V>
void describe(V& v, TrackingConfig& c) {
    v.choice("mode", c.mode, kTrackingModeNames);
    v.field("keyframe_below_inliers", c.keyframe_below_inliers, config::Range<int>{0, 100000});
    v.field("keyframe_below_peak_share", c.keyframe_below_peak_share, config::Range<double>{0.0, 1.0});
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
