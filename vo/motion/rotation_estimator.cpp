#include "vo/motion/rotation_estimator.hpp"

#include <algorithm>
#include <cmath>

#include "vo/motion/bearing_geometry.hpp"

namespace kuupvo::vo {

RotationEstimator::RotationEstimator(const RotationConfig& config, double focal_px)
    : config_(config),
      threshold_rad_(config.ransac_threshold_px / focal_px),
      cos_threshold_(std::cos(config.ransac_threshold_px / focal_px)) {}

int RotationEstimator::count_inliers(const Eigen::Matrix3d& R, const std::vector<Eigen::Vector3d>& ref,
                                     const std::vector<Eigen::Vector3d>& cur, std::vector<unsigned char>& mask) const {
    // Compared as cosines: no trigonometry in the inner loop of the RANSAC.
    mask.resize(ref.size());
    int n = 0;
    for (std::size_t i = 0; i < ref.size(); ++i) {
        mask[i] = (R * ref[i]).dot(cur[i]) > cos_threshold_ ? 1 : 0;
        n += mask[i];
    }
    return n;
}

void RotationEstimator::estimate(const std::vector<Eigen::Vector3d>& bearings_ref,
                                 const std::vector<Eigen::Vector3d>& bearings_cur, RotationEstimate& out) {
    out.ok = false;
    out.inliers = 0;
    out.R_cur_ref.setIdentity();
    out.median_parallax_deg = 0;
    const std::size_t n = std::min(bearings_ref.size(), bearings_cur.size());
    out.inlier_mask.assign(n, 0);
    if (n < 2) return;

    std::uniform_int_distribution<std::size_t> pick(0, n - 1);
    std::vector<Eigen::Vector3d> sample_from(2), sample_to(2);
    const std::vector<unsigned char> all;
    // Adaptive stop: enough iterations for a 99.9% chance of one all-inlier pair at the best inlier share so far.
    int iterations = config_.ransac_iterations;
    for (int iteration = 0; iteration < iterations; ++iteration) {
        const std::size_t a = pick(rng_), b = pick(rng_);
        // Two nearly parallel bearings leave the rotation about them free.
        if (a == b || angle_between(bearings_ref[a], bearings_ref[b]) < 10 * threshold_rad_) continue;
        sample_from[0] = bearings_ref[a];
        sample_from[1] = bearings_ref[b];
        sample_to[0] = bearings_cur[a];
        sample_to[1] = bearings_cur[b];
        const Eigen::Matrix3d R = fit_rotation(sample_from, sample_to, all);
        const int inliers = count_inliers(R, bearings_ref, bearings_cur, candidate_mask_);
        if (inliers > out.inliers) {
            out.inliers = inliers;
            out.R_cur_ref = R;
            out.inlier_mask.swap(candidate_mask_);
            const double share = static_cast<double>(inliers) / static_cast<double>(n);
            const double miss = 1.0 - share * share;
            if (miss <= 0.0) break;
            iterations = std::min(iterations, static_cast<int>(std::ceil(std::log(1e-3) / std::log(miss))) + 1);
        }
    }
    if (out.inliers < 2) {
        out.inliers = 0;
        out.inlier_mask.assign(n, 0);
        return;
    }
    // Least squares on the inliers, twice, as the refit can take in a few more pairs.
    for (int refit = 0; refit < 2; ++refit) {
        out.R_cur_ref = fit_rotation(bearings_ref, bearings_cur, out.inlier_mask);
        out.inliers = count_inliers(out.R_cur_ref, bearings_ref, bearings_cur, out.inlier_mask);
    }
    parallax_.resize(n);
    for (std::size_t i = 0; i < n; ++i) parallax_[i] = angle_between(out.R_cur_ref * bearings_ref[i], bearings_cur[i]);
    out.median_parallax_deg = rad_to_deg(median_in_place(parallax_));
    out.ok = out.inliers >= 2;
}

}  // namespace kuupvo::vo
