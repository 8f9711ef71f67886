#include "vo/motion/pnp_estimator.hpp"

#include <cmath>

#include <Eigen/Cholesky>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include "vo/motion/bearing_geometry.hpp"

namespace kuupvo::vo {

namespace {
/// The prediction's refined pose replaces RANSAC's only with this many times its inliers: when both fit, RANSAC's
/// sample of the measurements is the better start (measured on KITTI); when RANSAC's minimal samples of the
/// rover's near-planar ground misled it, the prediction keeps far more points (measured on kuupvo-synth drives).
constexpr double kPriorMargin = 1.3;

}  // namespace

PnpEstimator::PnpEstimator(const PnpConfig& config, double focal_px) : config_(config), focal_px_(focal_px) {}

void PnpEstimator::refine(const std::vector<Eigen::Vector3d>& points_w, const std::vector<Eigen::Vector3d>& bearings,
                          const std::vector<unsigned char>& use, Pose& T_c_w) const {
    const double huber_rad = config_.huber_px / focal_px_;
    for (int iteration = 0; iteration < config_.refine_iterations; ++iteration) {
        // The normal equations in 3x3 blocks, cheaper than forming each 3x6 Jacobian and multiplying it out. With
        // D = (I - f f^T) / depth, the derivative of the bearing f by the transformed point, and S = skew(p_c), the
        // Jacobian is J = [-D S, D]. D is symmetric and (I - f f^T) idempotent, so with A = D^T D =
        // (I - f f^T) / depth^2: J^T J = [[S^T A S, S A], [(S A)^T, A]] and J^T r = [p_c x (D r), D r].
        Eigen::Matrix3d rotation_block = Eigen::Matrix3d::Zero(), cross_block = Eigen::Matrix3d::Zero();
        Eigen::Matrix3d translation_block = Eigen::Matrix3d::Zero();
        Eigen::Matrix<double, 6, 1> gradient = Eigen::Matrix<double, 6, 1>::Zero();
        double inverse_depth_sum = 0;
        int used = 0;
        for (std::size_t i = 0; i < points_w.size(); ++i) {
            if (!use.empty() && !use[i]) continue;
            const Eigen::Vector3d p_c = T_c_w * points_w[i];
            const double depth = p_c.norm();
            if (depth < 1e-9) continue;
            const Eigen::Vector3d f = p_c / depth;
            // Residual: the chord between predicted and observed bearings, about the angle between them, and
            // defined everywhere on the sphere (a tangent-plane residual would vanish for opposite directions).
            const Eigen::Vector3d r = f - bearings[i];
            const double error = r.norm();
            const double weight = error <= huber_rad ? 1.0 : huber_rad / error;
            const Eigen::Vector3d D_r = (r - f * f.dot(r)) / depth;
            const Eigen::Matrix3d A = weight * (Eigen::Matrix3d::Identity() - f * f.transpose()) / (depth * depth);
            const Eigen::Matrix3d S = skew(p_c);
            const Eigen::Matrix3d S_A = S * A;
            rotation_block.noalias() -= S_A * S;  // S^T A S, as S^T = -S
            cross_block += S_A;
            translation_block += A;
            gradient.head<3>() += weight * p_c.cross(D_r);
            gradient.tail<3>() += weight * D_r;
            inverse_depth_sum += 1.0 / depth;
            ++used;
        }
        if (used < 3) return;
        Eigen::Matrix<double, 6, 6> normal;
        normal << rotation_block, cross_block, cross_block.transpose(), translation_block;
        const Eigen::Matrix<double, 6, 1> step = -normal.ldlt().solve(gradient);
        if (!step.allFinite()) return;
        T_c_w = exp_se3_left(step, T_c_w);
        // Converged when the step moves a typical point by a thousandth of a pixel: Gauss-Newton near its minimum
        // gets there in two or three iterations, and further ones change nothing a pose consumer could see.
        const double typical_move_rad = step.head<3>().norm() + step.tail<3>().norm() * inverse_depth_sum / used;
        if (typical_move_rad * focal_px_ < 1e-3) return;
    }
}

int PnpEstimator::classify(const std::vector<Eigen::Vector3d>& points_w, const std::vector<Eigen::Vector3d>& bearings,
                           const Pose& T_c_w, double widen, PnpResult& out) const {
    const double threshold_rad = widen * config_.ransac_threshold_px / focal_px_;
    out.inlier_mask.assign(points_w.size(), 0);
    int inliers = 0;
    double sum_sq = 0;
    for (std::size_t i = 0; i < points_w.size(); ++i) {
        const double error = angle_between(T_c_w * points_w[i], bearings[i]);
        if (error >= threshold_rad) continue;
        out.inlier_mask[i] = 1;
        ++inliers;
        sum_sq += error * error;
    }
    out.rms_error_px = inliers > 0 ? std::sqrt(sum_sq / inliers) * focal_px_ : 0.0;
    return inliers;
}

bool PnpEstimator::estimate(const std::vector<Eigen::Vector3d>& points_w, const std::vector<Eigen::Vector3d>& bearings,
                            const Pose* prior, PnpResult& out) {
    out.ok = false;
    out.ransac = false;
    out.inliers = 0;
    out.rms_error_px = 0;
    const std::size_t n = std::min(points_w.size(), bearings.size());
    out.inlier_mask.assign(n, 0);
    if (static_cast<int>(n) < config_.min_correspondences) return false;

    // The prediction first. A prediction may err by several pixels after a jolt, so its inliers are first selected
    // at 8 times the threshold; where nearly every pair agrees with its refined pose, that pose is the answer.
    if (prior) {
        Pose T_c_w = *prior;
        out.inliers = refine_from(points_w, bearings, 8.0, T_c_w, out);
        out.T_c_w = T_c_w;
        if (out.inliers >= config_.min_inliers &&
            out.inliers >= config_.prior_min_inlier_ratio * static_cast<double>(n)) {
            out.ok = true;
            return true;
        }
    }

    out.ransac = true;
    const double min_z = std::cos(deg_to_rad(config_.max_off_axis_deg));
    fit_index_.clear();
    fit_points_.clear();
    fit_image_.clear();
    for (std::size_t i = 0; i < n; ++i) {
        const Eigen::Vector3d b = bearings[i].normalized();
        if (b.z() < min_z) continue;
        fit_index_.push_back(static_cast<int>(i));
        fit_points_.emplace_back(points_w[i].x(), points_w[i].y(), points_w[i].z());
        fit_image_.emplace_back(b.x() / b.z(), b.y() / b.z());
    }
    if (static_cast<int>(fit_index_.size()) >= config_.min_correspondences) {
        cv::Mat rvec, tvec;
        if (prior) {
            const Eigen::AngleAxisd aa(prior->rotation());
            const Eigen::Vector3d r = aa.angle() * aa.axis();
            rvec = (cv::Mat_<double>(3, 1) << r.x(), r.y(), r.z());
            tvec = (cv::Mat_<double>(3, 1) << prior->translation().x(), prior->translation().y(),
                    prior->translation().z());
        }
        const bool found = cv::solvePnPRansac(fit_points_, fit_image_, cv::Mat::eye(3, 3, CV_64F), cv::noArray(), rvec,
                                              tvec, prior != nullptr, config_.ransac_iterations,
                                              static_cast<float>(config_.ransac_threshold_px / focal_px_),
                                              config_.ransac_confidence, ransac_inliers_, cv::SOLVEPNP_EPNP);
        if (found && static_cast<int>(ransac_inliers_.size()) >= config_.min_inliers) {
            Eigen::Vector3d r, t;
            cv::cv2eigen(rvec, r);
            cv::cv2eigen(tvec, t);
            const double angle = r.norm();
            const Eigen::Matrix3d R =
                angle < 1e-12 ? Eigen::Matrix3d::Identity() : Eigen::AngleAxisd(angle, r / angle).toRotationMatrix();
            // RANSAC's pose fits its inliers at the threshold, as a rule; but the pose solvePnPRansac returned at a
            // fast turn's first frame on the 160 degree fisheye fitted 5 of its 118 inliers (their median error was
            // 10 px), and the selection there lost the pose. Where fewer than half of them fit, it is refined on them
            // first. Both starts are refined when there are two (RANSAC's minimal samples of near-planar ground can
            // mislead it); the prediction stays only with kPriorMargin times the inliers.
            Pose T_c_w(R, t);
            const int fitting = classify(points_w, bearings, T_c_w, 1.0, candidate_);
            if (2 * fitting < static_cast<int>(ransac_inliers_.size())) {
                fit_mask_.assign(n, 0);
                for (const int k : ransac_inliers_)
                    fit_mask_[static_cast<std::size_t>(fit_index_[static_cast<std::size_t>(k)])] = 1;
                refine(points_w, bearings, fit_mask_, T_c_w);
            }
            const int inliers = refine_from(points_w, bearings, 1.0, T_c_w, candidate_);
            if (!prior || out.inliers <= kPriorMargin * inliers) {
                std::swap(out.inlier_mask, candidate_.inlier_mask);
                out.rms_error_px = candidate_.rms_error_px;
                out.inliers = inliers;
                out.T_c_w = T_c_w;
            }
        }
    }
    out.ok = out.inliers >= config_.min_inliers;
    return out.ok;
}

int PnpEstimator::refine_from(const std::vector<Eigen::Vector3d>& points_w,
                              const std::vector<Eigen::Vector3d>& bearings, double widest, Pose& T_c_w,
                              PnpResult& out) {
    // Inliers selected at `widest` times the threshold first, halved refinement by refinement down to the
    // configured one (which is applied twice): a start that errs by several pixels still converges, and wide-angle
    // bearings that RANSAC left out join here.
    double widen = widest;
    for (int pass = 0;; ++pass) {
        classify(points_w, bearings, T_c_w, widen, out);
        fit_mask_ = out.inlier_mask;
        refine(points_w, bearings, fit_mask_, T_c_w);
        if (widen <= 1.0 && pass > 0) break;
        widen = std::max(1.0, widen / 2);
    }
    return classify(points_w, bearings, T_c_w, 1.0, out);
}

}  // namespace kuupvo::vo
