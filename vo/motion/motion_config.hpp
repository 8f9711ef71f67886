#pragma once
// Thresholds of the motion estimators (the "vo.motion" block). Pixel thresholds are turned into angles with the
// caller's focal length [px] (the camera's fx), so the same numbers serve the pinhole and the fisheye models:
// every estimator here works on unit bearing vectors.
#include "common/config/schema.hpp"

namespace kuupvo::vo {

/// Rotation-only model: tells an in-place turn (or a camera that has not moved) from motion with a baseline.
/// Each key's meaning, unit and range are in describe() below, as for every struct of this file.
struct RotationConfig {
    double ransac_threshold_px = 1.5;
    int ransac_iterations = 200;
    double min_parallax_deg = 0.5;
};

template <class V>
void describe(V& v, RotationConfig& c) {
    v.field("ransac_threshold_px", c.ransac_threshold_px, config::Range<double>{1e-3, 100.0},
            config::Doc("rotation-only RANSAC inlier threshold: the angle between a bearing and its rotated match")
                .unit("px"));
    v.field("ransac_iterations", c.ransac_iterations, config::Range<int>{1, 100000},
            config::Doc("two-point rotation hypotheses tried"));
    v.field("min_parallax_deg", c.min_parallax_deg, config::Range<double>{0.0, 45.0},
            config::Doc("median parallax left after removing the rotation below which there is no usable baseline "
                        "(an in-place turn, or no motion)")
                .unit("deg"));
}

/// Two-view initialisation from the first keyframe and a later frame (essential matrix or homography).
struct TwoViewConfig {
    int min_matches = 50;
    double ransac_threshold_px = 1.5;
    double ransac_confidence = 0.999;
    int ransac_max_iterations = 300;
    double pixel_sigma = 1.0;
    double min_inlier_ratio = 0.3;
    double homography_ratio = 1.0;
    double ambiguity_ratio = 0.7;
    int min_triangulated = 40;
    double min_triangulation_angle_deg = 1.0;
    double max_off_axis_deg = 75.0;
};

template <class V>
void describe(V& v, TwoViewConfig& c) {
    v.field("min_matches", c.min_matches, config::Range<int>{5, 100000},
            config::Doc("correspondences needed to try a two-view initialisation"));
    v.field("ransac_threshold_px", c.ransac_threshold_px, config::Range<double>{1e-3, 100.0},
            config::Doc("RANSAC threshold of the essential-matrix and homography estimators").unit("px"));
    v.field("ransac_confidence", c.ransac_confidence, config::Range<double>{0.5, 0.999999},
            config::Doc("RANSAC confidence"));
    v.field("ransac_max_iterations", c.ransac_max_iterations, config::Range<int>{1, 100000},
            config::Doc("RANSAC iterations at most (OpenCV stops earlier at the confidence)"));
    v.field("pixel_sigma", c.pixel_sigma, config::Range<double>{1e-3, 100.0},
            config::Doc("assumed feature noise for the model scores").unit("px"));
    v.field("min_inlier_ratio", c.min_inlier_ratio, config::Range<double>{0.0, 1.0},
            config::Doc("the chosen model must explain this share of the pairs"));
    v.field("homography_ratio", c.homography_ratio, config::Range<double>{0.0, 1.0},
            config::Doc("the homography is chosen when S_H / (S_H + S_E) exceeds this; 1 never chooses it. 1 by "
                        "default: on the rover's ground the twofold ambiguity of the plane's decomposition was "
                        "resolved wrongly, while E, with the points off the plane, initialised right; "
                        "`config/kitti.json` uses 0.45")
                .tuned_on("kuupvo-synth drives"));
    v.field("ambiguity_ratio", c.ambiguity_ratio, config::Range<double>{0.0, 1.0},
            config::Doc("the second-best pose candidate may triangulate at most this share of the best one's points"));
    v.field("min_triangulated", c.min_triangulated, config::Range<int>{1, 100000},
            config::Doc("points that must triangulate in front of both cameras"));
    v.field("min_triangulation_angle_deg", c.min_triangulation_angle_deg, config::Range<double>{0.0, 45.0},
            config::Doc("median triangulation angle of those points at least (no initialisation without baseline)")
                .unit("deg"));
    v.field("max_off_axis_deg", c.max_off_axis_deg, config::Range<double>{1.0, 89.0},
            config::Doc("bearings farther off the optical axis stay out of the E/H fit").unit("deg"));
}

/// Checks on every newly triangulated point (at initialisation and at keyframes).
struct TriangulationConfig {
    double min_angle_deg = 1.0;
    double max_error_px = 2.0;
};

template <class V>
void describe(V& v, TriangulationConfig& c) {
    v.field("min_angle_deg", c.min_angle_deg, config::Range<double>{0.0, 90.0},
            config::Doc("a new point's two viewing rays must meet at this angle at least (in `keyframe_matching`, "
                        "the rays from the earliest keyframe that saw the feature and the new keyframe; "
                        "`config/kitti.json`: 0.5)")
                .unit("deg"));
    v.field("max_error_px", c.max_error_px, config::Range<double>{1e-3, 100.0},
            config::Doc("a new point's reprojection error in both views at most").unit("px"));
}

/// Tracking against map points: PnP RANSAC, then Gauss-Newton on the reprojection (angular) error.
struct PnpConfig {
    int min_correspondences = 12;
    int min_inliers = 15;
    double ransac_threshold_px = 2.0;
    int ransac_iterations = 100;
    double ransac_confidence = 0.99;
    int refine_iterations = 10;
    double huber_px = 1.0;
    double max_off_axis_deg = 75.0;
    double prior_min_inlier_ratio = 0.95;
};

template <class V>
void describe(V& v, PnpConfig& c) {
    v.field("min_correspondences", c.min_correspondences, config::Range<int>{6, 100000},
            config::Doc("map points needed to try PnP"));
    v.field("min_inliers", c.min_inliers, config::Range<int>{4, 100000},
            config::Doc("inliers needed to accept the pose"));
    v.field("ransac_threshold_px", c.ransac_threshold_px, config::Range<double>{1e-3, 100.0},
            config::Doc("RANSAC and final inlier threshold").unit("px"));
    v.field("ransac_iterations", c.ransac_iterations, config::Range<int>{1, 100000}, config::Doc("RANSAC iterations"));
    v.field("ransac_confidence", c.ransac_confidence, config::Range<double>{0.5, 0.999999},
            config::Doc("RANSAC confidence (`config/kitti.json`: 0.95)"));
    v.field("refine_iterations", c.refine_iterations, config::Range<int>{0, 100},
            config::Doc("Gauss-Newton iterations on the inliers"));
    v.field("huber_px", c.huber_px, config::Range<double>{1e-3, 100.0},
            config::Doc("Huber threshold of the refinement").unit("px"));
    v.field("max_off_axis_deg", c.max_off_axis_deg, config::Range<double>{1.0, 89.0},
            config::Doc("bearings farther off the optical axis stay out of the RANSAC stage").unit("deg"));
    v.field("prior_min_inlier_ratio", c.prior_min_inlier_ratio, config::Range<double>{0.5, 1.0},
            config::Doc("a prediction whose refined pose holds at least this share of the correspondences as "
                        "inliers is taken without RANSAC (1: only when all are); where more of the pairs disagree, "
                        "RANSAC's start can matter"));
}

/// The "vo.motion" block.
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
