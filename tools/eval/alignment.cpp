#include "tools/eval/alignment.hpp"

#include <limits>

#include "common/log.hpp"

namespace kuupvo::eval {

std::string_view align_mode_name(AlignMode mode) {
    switch (mode) {
        case AlignMode::none: return "none";
        case AlignMode::se3: return "se3";
        case AlignMode::sim3: return "sim3";
        case AlignMode::origin: return "origin";
    }
    return "?";
}

Result<Similarity> origin_alignment(const Trajectory& est, const Trajectory& ref) {
    if (est.empty() || ref.empty()) return make_error("origin alignment needs at least one pose pair");
    const Pose T_ref_est = ref.poses.front() * est.poses.front().inverse();
    Similarity s;
    s.R_ref_est = T_ref_est.rotation_matrix();
    s.t_ref_est = T_ref_est.translation();
    return s;
}

Pose Similarity::operator*(const Pose& T_est_b) const {
    return Pose(Eigen::Matrix3d(R_ref_est * T_est_b.rotation_matrix()), (*this) * T_est_b.translation());
}

Result<Similarity> umeyama(const std::vector<Eigen::Vector3d>& est, const std::vector<Eigen::Vector3d>& ref,
                           bool with_scale, std::size_t count) {
    if (est.size() != ref.size())
        return make_error(log::str("alignment needs as many estimate points (", est.size(), ") as reference points (",
                                   ref.size(), ")"));
    if (count > est.size())
        return make_error(
            log::str("alignment over the first ", count, " poses, but only ", est.size(), " pairs exist"));
    const std::size_t n = count == 0 ? est.size() : count;
    if (n < 3) return make_error(log::str("alignment needs at least 3 pose pairs, got ", n));

    // Eq. 34-38: means, variance of the estimate, covariance (reference x estimate).
    Eigen::Vector3d mean_est = Eigen::Vector3d::Zero(), mean_ref = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < n; ++i) {
        mean_est += est[i];
        mean_ref += ref[i];
    }
    mean_est /= static_cast<double>(n);
    mean_ref /= static_cast<double>(n);
    double variance_est = 0;
    Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
    for (std::size_t i = 0; i < n; ++i) {
        const Eigen::Vector3d de = est[i] - mean_est;
        variance_est += de.squaredNorm();
        covariance += (ref[i] - mean_ref) * de.transpose();
    }
    variance_est /= static_cast<double>(n);
    covariance /= static_cast<double>(n);

    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(covariance, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const Eigen::Vector3d d = svd.singularValues();
    int rank = 0;
    for (int i = 0; i < 3; ++i) rank += d(i) > std::numeric_limits<double>::epsilon() ? 1 : 0;
    if (rank < 2)
        return make_error("alignment is degenerate: the positions lie on a line or a point (covariance rank < 2)");

    // Eq. 43: flip the smallest axis when U V^T would be a reflection.
    Eigen::Vector3d S(1, 1, 1);
    if (svd.matrixU().determinant() * svd.matrixV().determinant() < 0) S(2) = -1;
    Similarity result;
    result.R_ref_est = svd.matrixU() * S.asDiagonal() * svd.matrixV().transpose();
    result.scale = with_scale ? d.dot(S) / variance_est : 1.0;                 // eq. 42
    result.t_ref_est = mean_ref - result.scale * result.R_ref_est * mean_est;  // eq. 41
    return result;
}

Trajectory transformed(const Trajectory& est, const Similarity& transform) {
    Trajectory out;
    out.stamps = est.stamps;
    out.poses.reserve(est.size());
    for (const Pose& T_est_b : est.poses) out.poses.push_back(transform * T_est_b);
    return out;
}

}  // namespace kuupvo::eval
