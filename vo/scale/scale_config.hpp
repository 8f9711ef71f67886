#pragma once
// The "vo.scale" block: metric scale from the camera height above the ground and from wheel odometry, and wheel
// slip from their disagreement with vision (vo/scale/scale_estimator.hpp).
#include "common/config/schema.hpp"

namespace kuupvo::vo {

/// Scale from the ground plane under the camera (vo/scale/ground_plane.hpp).
struct CameraHeightScaleConfig {
    bool enabled = true;              ///< measure the scale from the camera height at every keyframe
    double min_below_horizon_deg = 5; ///< points seen at least this far below the horizon count as ground
                                      ///< candidates [deg], [0, 80]
    int min_points = 15;              ///< ground candidates and plane inliers needed for a measurement, [3, 100000]
    double inlier_distance = 0.04;    ///< plane inlier threshold as a share of the camera height, [0.001, 0.5]
    double max_tilt_deg = 15;         ///< the plane's normal must be within this of the mount's "up" [deg], [0, 60]
    int iterations = 150;             ///< RANSAC plane hypotheses per keyframe, [1, 10000]
    double uncertainty = 0.03;        ///< smallest relative uncertainty of the height scale (the ground is never a
                                      ///< true plane), [0.001, 1]
};

template <class V>
void describe(V& v, CameraHeightScaleConfig& c) {
    v.field("enabled", c.enabled);
    v.field("min_below_horizon_deg", c.min_below_horizon_deg, config::Range<double>{0, 80});
    v.field("min_points", c.min_points, config::Range<int>{3, 100000});
    v.field("inlier_distance", c.inlier_distance, config::Range<double>{0.001, 0.5});
    v.field("max_tilt_deg", c.max_tilt_deg, config::Range<double>{0, 60});
    v.field("iterations", c.iterations, config::Range<int>{1, 10000});
    v.field("uncertainty", c.uncertainty, config::Range<double>{0.001, 1});
}

/// Scale from the distance the wheels report between keyframes.
struct WheelScaleConfig {
    bool enabled = true;              ///< use wheel odometry when the daemon has any
    double min_distance_m = 0.08;     ///< a keyframe is compared with the newest earlier one at least this far
                                      ///< back by the wheels [m], [0.001, 100]
    double max_rotation_deg = 8;      ///< pairs that turned more are left out: the camera swings around the
                                      ///< turning centre while the wheels report nothing [deg], [0, 180]
    double max_extrapolation_s = 0.5; ///< wheel distance is extrapolated at most this far past the newest reading
                                      ///< [s], [0, 10]
    double uncertainty = 0.01;        ///< smallest relative uncertainty of the wheel scale (the wheel radius is
                                      ///< known this well), [0.001, 1]
};

template <class V>
void describe(V& v, WheelScaleConfig& c) {
    v.field("enabled", c.enabled);
    v.field("min_distance_m", c.min_distance_m, config::Range<double>{0.001, 100});
    v.field("max_rotation_deg", c.max_rotation_deg, config::Range<double>{0, 180});
    v.field("max_extrapolation_s", c.max_extrapolation_s, config::Range<double>{0, 10});
    v.field("uncertainty", c.uncertainty, config::Range<double>{0.001, 1});
}

/// Fusing the measurements of the recent keyframes.
struct ScaleFusionConfig {
    int window_keyframes = 10;        ///< keyframes whose measurements are fused, [3, 10000]
    /// Measurements younger than this are fused too, beyond the window_keyframes newest [s], [0, 3600]: where
    /// keyframes come quickly (KITTI's 1.2 m per frame makes one at nearly every frame) ten keyframes span a
    /// second, too little to average out the noise of each one's ground plane.
    double window_s = 10;
    double outlier_mads = 3.0;        ///< measurements farther from the window's median than this many median
                                      ///< absolute deviations are rejected, [1, 100]
    int min_measurements = 5;         ///< inliers a source needs in the window before it counts, [1, 10000]
    double metric_below = 0.04;       ///< scale_is_metric once the fused relative uncertainty is below this,
                                      ///< [0.001, 1]
};

template <class V>
void describe(V& v, ScaleFusionConfig& c) {
    v.field("window_keyframes", c.window_keyframes, config::Range<int>{3, 10000});
    v.field("window_s", c.window_s, config::Range<double>{0, 3600});
    v.field("outlier_mads", c.outlier_mads, config::Range<double>{1, 100});
    v.field("min_measurements", c.min_measurements, config::Range<int>{1, 10000});
    v.field("metric_below", c.metric_below, config::Range<double>{0.001, 1});
}

/// Wheel slip: the wheels turned farther than vision saw the rover move.
struct SlipConfig {
    bool enabled = true;              ///< estimate slip when there is wheel odometry
    double window_s = 0.5;            ///< the distances are compared over this much time [s], [0.05, 60]
    double min_wheel_distance_m = 0.03; ///< less wheel travel over the window gives no slip estimate [m],
                                      ///< [0.001, 100]
    double detect_ratio = 0.25;       ///< a slip ratio above this starts a slip episode, (0, 1]
    double clear_ratio = 0.12;        ///< one below this ends it, [0, detect_ratio)
};

template <class V>
void describe(V& v, SlipConfig& c) {
    v.field("enabled", c.enabled);
    v.field("window_s", c.window_s, config::Range<double>{0.05, 60});
    v.field("min_wheel_distance_m", c.min_wheel_distance_m, config::Range<double>{0.001, 100});
    v.field("detect_ratio", c.detect_ratio, config::Range<double>{1e-3, 1});
    v.field("clear_ratio", c.clear_ratio, config::Range<double>{0, 1});
    v.check(c.clear_ratio < c.detect_ratio, "clear_ratio", "must be smaller than detect_ratio");
}

struct ScaleConfig {
    bool enabled = true;              ///< estimate the metric scale; false: poses stay in VO units
    double camera_height_m = 0.4;     ///< optical centre above the ground under the rover [m], [0.01, 100]
    double camera_pitch_down_deg = 15; ///< optical axis below the rover's forward axis [deg], [-45, 89]
    double first_scale_wait_s = 10;   ///< a pose that has moved from the origin waits at most this long (capture
                                      ///< time) for the scale's first measurement; after it, poses go out in VO
                                      ///< units until one comes [s], [0, 3600]
    CameraHeightScaleConfig height;
    WheelScaleConfig wheels;
    ScaleFusionConfig fusion;
    SlipConfig slip;
};

template <class V>
void describe(V& v, ScaleConfig& c) {
    v.field("enabled", c.enabled);
    v.field("camera_height_m", c.camera_height_m, config::Range<double>{0.01, 100});
    v.field("camera_pitch_down_deg", c.camera_pitch_down_deg, config::Range<double>{-45, 89});
    v.field("first_scale_wait_s", c.first_scale_wait_s, config::Range<double>{0, 3600});
    v.section("height", c.height);
    v.section("wheels", c.wheels);
    v.section("fusion", c.fusion);
    v.section("slip", c.slip);
}

}  // namespace kuupvo::vo
