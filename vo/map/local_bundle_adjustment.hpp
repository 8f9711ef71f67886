#pragma once
// Local bundle adjustment over the map's sliding window: the keyframe poses and the points seen by at least two
// window keyframes are refined together on the bearing error in the observed bearing's tangent plane
// (vo/map/bearing_cost.hpp; times the focal length, so the robust loss and the outlier threshold are in pixels). The
// oldest vo.ba.fixed_keyframes poses stay fixed: a monocular map has a 7-dof gauge (pose and scale), which two fixed
// poses hold. With vo.ba.hold_window_scale, a prior also holds the length of the path through the window's
// keyframes where it was before, so that the window's scale is what all its keyframes carried from the adjustments
// before, not only the two oldest ones' baseline.
//
// The solver is Levenberg-Marquardt with the points eliminated (Schur complement), written for this problem: a few
// free cameras and a thousand points. On windows of this size a general solver (Ceres) spent nearly all of its work
// in its own machinery rather than the residuals (docs/decisions.md).
//
// At a keyframe, after adding its points:  auto report = adjust_local_window(map, config.ba, focal_px);
// Observations that still err by more than vo.ba.outlier_px afterwards are removed from the map.
#include "common/config/schema.hpp"
#include "common/result.hpp"
#include "vo/map/map.hpp"

namespace kuupvo::vo {

/// The "vo.ba" block; each key's meaning, unit and range are in describe() below.
struct BundleAdjustmentConfig {
    bool enabled = true;
    int window_keyframes = 7;
    int fixed_keyframes = 2;
    int max_iterations = 10;
    double huber_px = 1.5;
    double outlier_px = 4.0;
    bool hold_window_scale = true;
    double window_scale_stiffness_px = 1000.0;
};

template <class V>
void describe(V& v, BundleAdjustmentConfig& c) {
    v.field("enabled", c.enabled, config::Doc("run the local bundle adjustment at each keyframe"));
    v.field("window_keyframes", c.window_keyframes, config::Range<int>{2, 100},
            config::Doc("keyframes in the window (and in the local map)"));
    v.field("fixed_keyframes", c.fixed_keyframes, config::Range<int>{1, 100},
            config::Doc("oldest window poses held fixed: they hold the monocular gauge (pose and scale)"));
    v.field("max_iterations", c.max_iterations, config::Range<int>{1, 1000},
            config::Doc("Levenberg-Marquardt iterations at most"));
    v.field("huber_px", c.huber_px, config::Range<double>{1e-3, 100.0}, config::Doc("Huber loss threshold").unit("px"));
    v.field("outlier_px", c.outlier_px, config::Range<double>{1e-3, 1000.0},
            config::Doc("observations erring by more after the adjustment are removed from the map").unit("px"));
    v.field("hold_window_scale", c.hold_window_scale,
            config::Doc("a prior holds the length of the path through the window's keyframes where it was before "
                        "the adjustment. Bearings cannot see the scale, and without it the two fixed poses' baseline "
                        "alone sets it: when the window slides, a short or poorly adjusted pair can rescale every free "
                        "keyframe at once")
                .tuned_on("kuupvo-synth drives"));
    v.field("window_scale_stiffness_px", c.window_scale_stiffness_px, config::Range<double>{1e-3, 1e9},
            config::Doc("that prior's weight: residual in pixels (as the bearings') per 100 % change of the path "
                        "length")
                .unit("px")
                .tuned_on("kuupvo-synth drives"));
    v.check(c.fixed_keyframes < c.window_keyframes, "fixed_keyframes", "must be smaller than window_keyframes");
}

struct BundleAdjustmentReport {
    int keyframes = 0;             ///< poses in the problem (fixed ones included)
    int points = 0;                ///< points refined
    int observations = 0;          ///< residuals
    double initial_rms_px = 0;     ///< RMS reprojection error before [px]
    double final_rms_px = 0;       ///< after, over the observations kept [px]
    int removed_observations = 0;  ///< outliers taken out of the map afterwards
    int iterations = 0;
};

/// An error where the window holds a non-finite pose or point; a map with nothing to adjust gives an empty report.
Result<BundleAdjustmentReport> adjust_local_window(Map& map, const BundleAdjustmentConfig& config, double focal_px);

}  // namespace kuupvo::vo
