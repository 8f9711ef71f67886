#pragma once
// Rotation-only motion between two views, for in-place (tank) turns and for telling a camera that has not moved from
// one that has: a two-point RANSAC over bearing pairs, refined on its inliers, and the median parallax that is left
// once the rotation is taken out.
//
// Per frame:  estimator.estimate(bearings_ref, bearings_cur, estimate);  if (estimator.is_rotation_only(estimate)) ...
// The pairs are index-aligned (bearings_ref[i] matches bearings_cur[i]). The estimate's buffers are reused.
#include <random>
#include <vector>

#include <Eigen/Core>

#include "vo/motion/motion_config.hpp"

namespace kuupvo::vo {

struct RotationEstimate {
    bool ok = false;  ///< false when there were too few pairs for a rotation
    Eigen::Matrix3d R_cur_ref =
        Eigen::Matrix3d::Identity();  ///< maps reference-camera directions into the current camera
    int inliers = 0;
    std::vector<unsigned char> inlier_mask;  ///< per pair, 1 for an inlier of the rotation
    double median_parallax_deg = 0;          ///< median over all pairs of the angle between b_cur and R b_ref [deg]
};

class RotationEstimator {
public:
    RotationEstimator(const RotationConfig& config, double focal_px);

    void estimate(const std::vector<Eigen::Vector3d>& bearings_ref, const std::vector<Eigen::Vector3d>& bearings_cur,
                  RotationEstimate& out);

    /// True when the residual parallax is too small for a baseline: a pure rotation or no motion at all.
    bool is_rotation_only(const RotationEstimate& estimate) const {
        return estimate.ok && estimate.median_parallax_deg < config_.min_parallax_deg;
    }

private:
    int count_inliers(const Eigen::Matrix3d& R, const std::vector<Eigen::Vector3d>& ref,
                      const std::vector<Eigen::Vector3d>& cur, std::vector<unsigned char>& mask) const;

    RotationConfig config_;
    double threshold_rad_;
    double cos_threshold_;
    std::mt19937 rng_{20240611u};  // fixed seed: the same input gives the same estimate
    std::vector<unsigned char> candidate_mask_;
    std::vector<double> parallax_;
};

}  // namespace kuupvo::vo
