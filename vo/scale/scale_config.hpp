#pragma once
// The "vo.scale" block: metric scale from the camera height above the ground and from wheel odometry, and wheel
// slip from their disagreement with vision (vo/scale/scale_estimator.hpp).
#include "common/config/schema.hpp"

namespace kuupvo::vo {

/// Scale from the ground plane under the camera (vo/scale/ground_plane.hpp). Each key's meaning, unit and range
/// are in describe() below, as for every struct of this file.
struct CameraHeightScaleConfig {
    bool enabled = true;
    double min_below_horizon_deg = 5;
    int min_points = 15;
    double inlier_distance = 0.04;
    double max_tilt_deg = 15;
    int iterations = 150;
    double uncertainty = 0.03;
};

template <class V>
void describe(V& v, CameraHeightScaleConfig& c) {
    v.field("enabled", c.enabled, config::Doc("measure the scale from the camera height at every keyframe"));
    v.field("min_below_horizon_deg", c.min_below_horizon_deg, config::Range<double>{0, 80},
            config::Doc("points seen at least this far below the horizon are ground candidates").unit("deg"));
    v.field("min_points", c.min_points, config::Range<int>{3, 100000},
            config::Doc("candidates, and plane inliers, needed for a measurement"));
    v.field("inlier_distance", c.inlier_distance, config::Range<double>{0.001, 0.5},
            config::Doc("plane inlier threshold as a share of the camera height"));
    v.field("max_tilt_deg", c.max_tilt_deg, config::Range<double>{0, 60},
            config::Doc("a plane whose normal is farther than this from the mount's up is not the ground").unit("deg"));
    v.field("iterations", c.iterations, config::Range<int>{1, 10000},
            config::Doc("RANSAC plane hypotheses per keyframe"));
    v.field("uncertainty", c.uncertainty, config::Range<double>{0.001, 1},
            config::Doc("least relative uncertainty of the height scale (the ground is never a true plane)"));
}

/// Scale from the distance the wheels report between keyframes.
struct WheelScaleConfig {
    bool enabled = true;
    double min_distance_m = 0.08;
    double max_rotation_deg = 8;
    double max_extrapolation_s = 0.5;
    double uncertainty = 0.01;
    double max_speed_mps = 5;
    int restart_after_readings = 10;
};

template <class V>
void describe(V& v, WheelScaleConfig& c) {
    v.field("enabled", c.enabled, config::Doc("use wheel odometry when there is any (`wheel_odometry`)"));
    v.field("min_distance_m", c.min_distance_m, config::Range<double>{0.001, 100},
            config::Doc("a keyframe is compared with the newest earlier keyframe at least this far back by the wheels")
                .unit("m"));
    v.field("max_rotation_deg", c.max_rotation_deg, config::Range<double>{0, 180},
            config::Doc("pairs that turned more are left out (the camera swings around the turning centre while the "
                        "wheels report nothing)")
                .unit("deg"));
    v.field("max_extrapolation_s", c.max_extrapolation_s, config::Range<double>{0, 10},
            config::Doc("the wheel distance is extrapolated at most this far past the newest reading").unit("s"));
    v.field("uncertainty", c.uncertainty, config::Range<double>{0.001, 1},
            config::Doc("least relative uncertainty of the wheel scale (how well the wheel radius is known)"));
    v.field("max_speed_mps", c.max_speed_mps, config::Range<double>{0.01, 1000},
            config::Doc("a reading farther from the last than this speed allows is left out (and counted): a wrong "
                        "unit (millimetres read as metres) or a corrupt message; slipping wheels spin faster than the "
                        "rover drives, so leave a margin (KITTI's car: 40)")
                .unit("m/s"));
    v.field("restart_after_readings", c.restart_after_readings, config::Range<int>{2, 100000},
            config::Doc("this many readings in a row left out, but consistent among themselves (newer, not going "
                        "backwards, within `max_speed_mps`), start the wheel history afresh from them: a restarted "
                        "encoder counter, or a wrong reading taken earlier that the later ones contradict"));
}

/// Fusing the measurements of the recent keyframes.
struct ScaleFusionConfig {
    int window_keyframes = 10;
    double window_s = 10;
    double outlier_mads = 3.0;
    int min_measurements = 5;
    double metric_below = 0.04;
    double disagreement_sigmas = 3;
};

template <class V>
void describe(V& v, ScaleFusionConfig& c) {
    v.field("window_keyframes", c.window_keyframes, config::Range<int>{3, 10000},
            config::Doc("keyframes whose measurements are fused"));
    v.field("window_s", c.window_s, config::Range<double>{0, 3600},
            config::Doc("measurements younger than this are fused too, beyond the `window_keyframes` newest: where "
                        "keyframes come quickly (KITTI's 1.2 m per frame makes one at nearly every frame), ten of "
                        "them span a second, too little to average out the noise of each one's ground plane; 0: "
                        "keyframes only")
                .unit("s")
                .tuned_on("kitti-mini-straight"));
    v.field("outlier_mads", c.outlier_mads, config::Range<double>{1, 100},
            config::Doc("rejection threshold in (1.4826-scaled) median absolute deviations from the window's median, "
                        "never tighter than the source's uncertainty"));
    v.field("min_measurements", c.min_measurements, config::Range<int>{1, 10000},
            config::Doc("inliers a source needs in the window before it counts towards `scale_is_metric`"));
    v.field("metric_below", c.metric_below, config::Range<double>{0.001, 1},
            config::Doc("`scale_is_metric` once the fused relative uncertainty is below this"));
    v.field("disagreement_sigmas", c.disagreement_sigmas, config::Range<double>{1, 1000},
            config::Doc("a wheel scale farther from the camera height's than this many of their combined (1-sigma) "
                        "uncertainties is left out, logged and counted, and the scale is not called metric while it "
                        "lasts: one of the two is wrong (a wheel radius or unit, a camera height), and only the wheels "
                        "can be told to stay out"));
}

/// Wheel slip: the wheels turned farther than vision saw the rover move.
struct SlipConfig {
    bool enabled = true;
    double window_s = 0.5;
    double min_wheel_distance_m = 0.03;
    double detect_ratio = 0.25;
    double clear_ratio = 0.12;
};

template <class V>
void describe(V& v, SlipConfig& c) {
    v.field("enabled", c.enabled, config::Doc("estimate wheel slip when there is wheel odometry"));
    v.field("window_s", c.window_s, config::Range<double>{0.05, 60},
            config::Doc("the visual and the wheel distance are compared over this much time").unit("s"));
    v.field("min_wheel_distance_m", c.min_wheel_distance_m, config::Range<double>{0.001, 100},
            config::Doc("less wheel travel over the window (an in-place turn, standing still) gives no slip estimate")
                .unit("m"));
    v.field("detect_ratio", c.detect_ratio, config::Range<double>{1e-3, 1},
            config::Doc("a slip ratio (1 - visual / wheel distance) above this starts a slip episode"));
    v.field("clear_ratio", c.clear_ratio, config::Range<double>{0, 1}, config::Doc("one below this ends it"));
    v.check(c.clear_ratio < c.detect_ratio, "clear_ratio", "must be smaller than detect_ratio");
}

/// The "vo.scale" block.
struct ScaleConfig {
    bool enabled = true;
    double camera_height_m = 0.4;
    double camera_pitch_down_deg = 15;
    double first_scale_wait_s = 10;
    CameraHeightScaleConfig height;
    WheelScaleConfig wheels;
    ScaleFusionConfig fusion;
    SlipConfig slip;
};

template <class V>
void describe(V& v, ScaleConfig& c) {
    v.field("enabled", c.enabled,
            config::Doc("estimate the metric scale; `false`: poses stay in VO units and no wheel odometry is read"));
    v.field("camera_height_m", c.camera_height_m, config::Range<double>{0.01, 100},
            config::Doc("optical centre above the ground under the rover (KITTI: 1.65)").unit("m"));
    v.field("camera_pitch_down_deg", c.camera_pitch_down_deg, config::Range<double>{-45, 89},
            config::Doc("optical axis below the rover's forward axis (KITTI: 0); sets the expected ground normal")
                .unit("deg"));
    v.field("first_scale_wait_s", c.first_scale_wait_s, config::Range<double>{0, 3600},
            config::Doc("a pose that has moved from the origin before the scale's first measurement is withheld "
                        "(`VO_POSE` says initialising) for at most this long (capture time), and goes out at that "
                        "measurement's scale; past it, poses go out at 1 m per VO unit (never `scale_is_metric`) and "
                        "the first measurement applies from then on. No slip is estimated until a measured scale "
                        "exists")
                .unit("s"));
    v.section("height", c.height);
    v.section("wheels", c.wheels);
    v.section("fusion", c.fusion);
    v.section("slip", c.slip);
}

}  // namespace kuupvo::vo
