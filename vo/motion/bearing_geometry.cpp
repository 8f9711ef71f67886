#include "vo/motion/bearing_geometry.hpp"

#include <algorithm>

#include <Eigen/SVD>

namespace kuupvo::vo {

double median_in_place(std::vector<double>& values) {
    if (values.empty()) return 0.0;
    const auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
    std::nth_element(values.begin(), mid, values.end());
    return *mid;
}

double inverse_depth_along(const Pose& T_a_b, const Eigen::Vector3d& bearing_a, const Eigen::Vector3d& bearing_b) {
    // rho * X_a = R_a_b * bearing_b + rho * t_a_b must lie along bearing_a: the least-squares rho makes the part
    // of it across bearing_a as small as it can be.
    const Eigen::Vector3d a = bearing_a.normalized();
    const Eigen::Vector3d t = T_a_b.translation();
    const Eigen::Vector3d t_across = t - a * a.dot(t);
    const double baseline2 = t_across.squaredNorm();
    if (!(baseline2 > 1e-12 * t.squaredNorm())) return 0.0;
    const double inverse_depth = -(T_a_b.rotation() * bearing_b.normalized()).dot(t_across) / baseline2;
    return std::max(0.0, inverse_depth);
}

TriangulatedPoint triangulate(const Pose& T_w_a, const Pose& T_w_b, const Eigen::Vector3d& bearing_a,
                              const Eigen::Vector3d& bearing_b, const TriangulationConfig& config, double focal_px) {
    TriangulatedPoint out;
    // Rays in the common frame: c_a + s d_a and c_b + u d_b; the midpoint of their closest approach is the point.
    const Eigen::Vector3d d_a = T_w_a.rotation() * bearing_a.normalized();
    const Eigen::Vector3d d_b = T_w_b.rotation() * bearing_b.normalized();
    const Eigen::Vector3d& c_a = T_w_a.translation();
    const Eigen::Vector3d& c_b = T_w_b.translation();
    const Eigen::Vector3d baseline = c_b - c_a;
    const double cos_rays = d_a.dot(d_b);
    const double det = 1.0 - cos_rays * cos_rays;
    out.ray_angle_rad = angle_between(d_a, d_b);
    if (det < 1e-12) return out;  // parallel rays: no depth
    // Normal equations of min |c_a + s d_a - c_b - u d_b|^2 over s, u.
    const double s = (d_a.dot(baseline) - cos_rays * d_b.dot(baseline)) / det;
    const double u = (cos_rays * d_a.dot(baseline) - d_b.dot(baseline)) / det;
    out.p_w = 0.5 * ((c_a + s * d_a) + (c_b + u * d_b));
    if (s <= 0 || u <= 0) {
        out.check = TriangulationCheck::behind_camera;
        return out;
    }
    if (out.ray_angle_rad < deg_to_rad(config.min_angle_deg)) {
        out.check = TriangulationCheck::low_angle;
        return out;
    }
    const double max_error_rad = config.max_error_px / focal_px;
    if (angle_between(out.p_w - c_a, d_a) > max_error_rad || angle_between(out.p_w - c_b, d_b) > max_error_rad) {
        out.check = TriangulationCheck::high_error;
        return out;
    }
    out.check = TriangulationCheck::ok;
    return out;
}

Eigen::Matrix3d fit_rotation(const std::vector<Eigen::Vector3d>& from, const std::vector<Eigen::Vector3d>& to,
                             const std::vector<unsigned char>& use) {
    Eigen::Matrix3d correlation = Eigen::Matrix3d::Zero();
    for (std::size_t i = 0; i < from.size(); ++i)
        if (use.empty() || use[i]) correlation += to[i] * from[i].transpose();
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(correlation, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d reflection_fix = Eigen::Matrix3d::Identity();
    reflection_fix(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
    return svd.matrixU() * reflection_fix * svd.matrixV().transpose();
}

}  // namespace kuupvo::vo
