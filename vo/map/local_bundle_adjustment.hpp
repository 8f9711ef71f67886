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

struct BundleAdjustmentConfig {
    bool enabled = true;          ///< run the local bundle adjustment at keyframes
    int window_keyframes = 7;     ///< keyframes in the map's sliding window, [2, 100]
    int fixed_keyframes = 2;      ///< oldest window poses held fixed (the gauge), [1, 100]
    int max_iterations = 10;      ///< Levenberg-Marquardt iterations at most, [1, 1000]
    double huber_px = 1.5;        ///< Huber loss threshold [px], (0, 100]
    double outlier_px = 4.0;      ///< observations erring by more after the adjustment are removed [px], (0, 1000]
    bool hold_window_scale = true;  ///< hold the window's scale (its keyframes' path length) where it was
    double window_scale_stiffness_px = 1000.0;  ///< that prior's weight: px of residual per 100 % of length, (0, 1e9]
};

template <class V>
void describe(V& v, BundleAdjustmentConfig& c) {
    v.field("enabled", c.enabled);
    v.field("window_keyframes", c.window_keyframes, config::Range<int>{2, 100});
    v.field("fixed_keyframes", c.fixed_keyframes, config::Range<int>{1, 100});
    v.field("max_iterations", c.max_iterations, config::Range<int>{1, 1000});
    v.field("huber_px", c.huber_px, config::Range<double>{1e-3, 100.0});
    v.field("outlier_px", c.outlier_px, config::Range<double>{1e-3, 1000.0});
    v.field("hold_window_scale", c.hold_window_scale);
    v.field("window_scale_stiffness_px", c.window_scale_stiffness_px, config::Range<double>{1e-3, 1e9});
    v.check(c.fixed_keyframes < c.window_keyframes, "fixed_keyframes", "must be smaller than window_keyframes");
}

struct BundleAdjustmentReport {
    int keyframes = 0;              ///< poses in the problem (fixed ones included)
    int points = 0;                 ///< points refined
    int observations = 0;           ///< residuals
    double initial_rms_px = 0;      ///< RMS reprojection error before [px]
    double final_rms_px = 0;        ///< after, over the observations kept [px]
    int removed_observations = 0;   ///< outliers taken out of the map afterwards
    int iterations = 0;
};

/// An error where the window holds a non-finite pose or point; a map with nothing to adjust gives an empty report.
Result<BundleAdjustmentReport> adjust_local_window(Map& map, const BundleAdjustmentConfig& config, double focal_px);

}  // namespace kuupvo::vo
