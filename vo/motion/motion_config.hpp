#pragma once
// Thresholds of the motion estimators (the "vo.motion" block). Pixel thresholds are turned into angles with the
// caller's focal length [px] (the camera's fx), so the same numbers serve the pinhole and the fisheye models:
// every estimator here works on unit bearing vectors.
#include "common/config/schema.hpp"

namespace kuupvo::vo {

/// Rotation-only model: tells an in-place turn (or a camera that has not moved) from motion with a baseline.
struct RotationConfig {
    double ransac_threshold_px = 1.5;  ///< inlier threshold: angle between a bearing and its rotated match [px], (0, 100]
    int ransac_iterations = 200;       ///< two-point rotation hypotheses tried, [1, 100000]
    double min_parallax_deg = 0.5;     ///< median de-rotated parallax below which there is no usable baseline [deg], [0, 45]
};

template <class V>
void describe(V& v, RotationConfig& c) {
    v.field("ransac_threshold_px", c.ransac_threshold_px, config::Range<double>{1e-3, 100.0});
    v.field("ransac_iterations", c.ransac_iterations, config::Range<int>{1, 100000});
    v.field("min_parallax_deg", c.min_parallax_deg, config::Range<double>{0.0, 45.0});
}

/// Two-view initialisation from the first keyframe and a later frame (essential matrix or homography).
struct TwoViewConfig {
    int min_matches = 50;                   ///< correspondences needed to try at all, [5, 100000]
    double ransac_threshold_px = 1.5;       ///< RANSAC threshold of the E and H estimators [px], (0, 100]
    double ransac_confidence = 0.999;       ///< RANSAC confidence, [0.5, 0.999999]
    int ransac_max_iterations = 300;        ///< RANSAC iterations at most (OpenCV stops earlier at the confidence), [1, 100000]
    double pixel_sigma = 1.0;               ///< assumed feature noise for the model scores [px], (0, 100]
    double min_inlier_ratio = 0.3;          ///< the chosen model must explain this share of the fitted pairs, [0, 1]
    /// Homography chosen when S_H / (S_H + S_E) exceeds this, [0, 1]; 1 never chooses it. 1 by default: on the
    /// rover's ground the twofold ambiguity of the plane's decomposition was resolved wrongly (measured on
    /// kuupvo-synth drives), while E, with the points off the plane, initialised right.
    double homography_ratio = 1.0;
    double ambiguity_ratio = 0.7;           ///< the second-best pose may triangulate at most this share of the best's points, [0, 1]
    int min_triangulated = 40;              ///< points that must triangulate in front of both cameras, [1, 100000]
    double min_triangulation_angle_deg = 1.0;  ///< median triangulation angle of those points at least [deg]
    double max_off_axis_deg = 75.0;         ///< bearings farther off the optical axis stay out of E/H fitting [deg], [1, 89]
};

template <class V>
void describe(V& v, TwoViewConfig& c) {
    v.field("min_matches", c.min_matches, config::Range<int>{5, 100000});
    v.field("ransac_threshold_px", c.ransac_threshold_px, config::Range<double>{1e-3, 100.0});
    v.field("ransac_confidence", c.ransac_confidence, config::Range<double>{0.5, 0.999999});
    v.field("ransac_max_iterations", c.ransac_max_iterations, config::Range<int>{1, 100000});
    v.field("pixel_sigma", c.pixel_sigma, config::Range<double>{1e-3, 100.0});
    v.field("min_inlier_ratio", c.min_inlier_ratio, config::Range<double>{0.0, 1.0});
    v.field("homography_ratio", c.homography_ratio, config::Range<double>{0.0, 1.0});
    v.field("ambiguity_ratio", c.ambiguity_ratio, config::Range<double>{0.0, 1.0});
    v.field("min_triangulated", c.min_triangulated, config::Range<int>{1, 100000});
    v.field("min_triangulation_angle_deg", c.min_triangulation_angle_deg, config::Range<double>{0.0, 45.0});
    v.field("max_off_axis_deg", c.max_off_axis_deg, config::Range<double>{1.0, 89.0});
}

/// Checks on every newly triangulated point (at initialisation and at keyframes).
struct TriangulationConfig {
    double min_angle_deg = 1.0;   ///< angle between the two viewing rays at least [deg], [0, 90]
    double max_error_px = 2.0;    ///< reprojection error in both views at most [px], (0, 100]
};

template <class V>
void describe(V& v, TriangulationConfig& c) {
    v.field("min_angle_deg", c.min_angle_deg, config::Range<double>{0.0, 90.0});
    v.field("max_error_px", c.max_error_px, config::Range<double>{1e-3, 100.0});
}

/// Tracking against map points: PnP RANSAC, then Gauss-Newton on the reprojection (angular) error.
struct PnpConfig {
    int min_correspondences = 12;     ///< map points needed to try, [6, 100000]
    int min_inliers = 15;             ///< inliers needed to accept the pose, [4, 100000]
    double ransac_threshold_px = 2.0; ///< RANSAC and final inlier threshold [px], (0, 100]
    int ransac_iterations = 100;      ///< RANSAC iterations, [1, 100000]
    double ransac_confidence = 0.99;  ///< RANSAC confidence, [0.5, 0.999999]
    int refine_iterations = 10;       ///< Gauss-Newton iterations on the inliers, [0, 100]
    double huber_px = 1.0;            ///< Huber threshold of the refinement [px], (0, 100]
    double max_off_axis_deg = 75.0;   ///< bearings farther off the axis stay out of the RANSAC stage [deg], [1, 89]
    /// A prediction whose refined pose holds at least this share of the correspondences as inliers is taken without
    /// RANSAC, [0.5, 1]; 1: only when every one is. At 0.95 RANSAC is skipped on most frames of a slow drive, where
    /// the prediction is good, and on few at KITTI, whose share is lower; below it, where a tenth of the pairs
    /// disagree, RANSAC's start can matter (docs/decisions.md).
    double prior_min_inlier_ratio = 0.95;
};

template <class V>
void describe(V& v, PnpConfig& c) {
    v.field("min_correspondences", c.min_correspondences, config::Range<int>{6, 100000});
    v.field("min_inliers", c.min_inliers, config::Range<int>{4, 100000});
    v.field("ransac_threshold_px", c.ransac_threshold_px, config::Range<double>{1e-3, 100.0});
    v.field("ransac_iterations", c.ransac_iterations, config::Range<int>{1, 100000});
    v.field("ransac_confidence", c.ransac_confidence, config::Range<double>{0.5, 0.999999});
    v.field("refine_iterations", c.refine_iterations, config::Range<int>{0, 100});
    v.field("huber_px", c.huber_px, config::Range<double>{1e-3, 100.0});
    v.field("max_off_axis_deg", c.max_off_axis_deg, config::Range<double>{1.0, 89.0});
    v.field("prior_min_inlier_ratio", c.prior_min_inlier_ratio, config::Range<double>{0.5, 1.0});
}

struct MotionConfig {
    TwoViewConfig init;
    PnpConfig pnp;
    TriangulationConfig triangulation;
    RotationConfig rotation;
};

template <class V>
void describe(V& v, MotionConfig& c) {
    v.section("init", c.init);
    v.section("pnp", c.pnp);
    v.section("triangulation", c.triangulation);
    v.section("rotation", c.rotation);
}

}  // namespace kuupvo::vo
