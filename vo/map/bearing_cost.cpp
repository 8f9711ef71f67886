#include "vo/map/bearing_cost.hpp"

#include <cmath>

#include <Eigen/Geometry>

#include "vo/motion/bearing_geometry.hpp"

namespace kuupvo::vo {

namespace {

/// exp([w]x) and the left Jacobian of SO(3) at w: R(w + d) = exp([J_l(w) d]x) R(w) to first order in d.
void rotation_and_left_jacobian(const Eigen::Vector3d& w, Eigen::Matrix3d& R, Eigen::Matrix3d& J_l) {
    const double theta2 = w.squaredNorm();
    const Eigen::Matrix3d W = skew(w);
    const Eigen::Matrix3d W2 = W * W;
    double a, b, c;  // R = I + a W + b W^2,  J_l = I + b W + c W^2
    if (theta2 < 1e-10) {
        // Taylor series: a = 1 - t^2/6, b = 1/2 - t^2/24, c = 1/6 - t^2/120.
        a = 1 - theta2 / 6;
        b = 0.5 - theta2 / 24;
        c = 1.0 / 6 - theta2 / 120;
    } else {
        const double theta = std::sqrt(theta2);
        a = std::sin(theta) / theta;
        b = (1 - std::cos(theta)) / theta2;
        c = (theta - std::sin(theta)) / (theta2 * theta);
    }
    R = Eigen::Matrix3d::Identity() + a * W + b * W2;
    J_l = Eigen::Matrix3d::Identity() + b * W + c * W2;
}

}  // namespace

TangentBearingCost::TangentBearingCost(const Eigen::Vector3d& bearing, double focal_px)
    : bearing_(bearing.normalized()), focal_px_(focal_px) {
    // Any unit vector not along the bearing, crossed with it, starts the basis.
    const Eigen::Vector3d helper = std::abs(bearing_.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    const Eigen::Vector3d u = bearing_.cross(helper).normalized();
    const Eigen::Vector3d v = bearing_.cross(u);
    tangent_.row(0) = u.transpose();
    tangent_.row(1) = v.transpose();
}

bool TangentBearingCost::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
    const Eigen::Map<const Eigen::Vector3d> w(parameters[0]), t(parameters[0] + 3), p_w(parameters[1]);
    Eigen::Matrix3d R, J_l;
    rotation_and_left_jacobian(w, R, J_l);
    const Eigen::Vector3d rotated = R * p_w;
    const Eigen::Vector3d p_c = rotated + t;
    const double depth = p_c.norm();
    if (!(depth > 1e-9)) return false;
    const Eigen::Vector3d f = p_c / depth;
    if (!(f.dot(bearing_) > 0)) return false;
    Eigen::Map<Eigen::Vector2d> residual(residuals);
    residual = focal_px_ * (tangent_ * f);
    if (jacobians == nullptr) return true;
    // d residual / d p_c = focal * T (I - f f^T) / |p_c|.
    const Eigen::Matrix<double, 2, 3> d_r_d_pc =
        (focal_px_ / depth) * (tangent_ - (tangent_ * f) * f.transpose());
    if (jacobians[0] != nullptr) {
        Eigen::Map<Eigen::Matrix<double, 2, 6, Eigen::RowMajor>> d_camera(jacobians[0]);
        // d (R p_w) / d w = -[R p_w]x J_l(w);  d p_c / d t = I.
        d_camera.leftCols<3>() = -d_r_d_pc * skew(rotated) * J_l;
        d_camera.rightCols<3>() = d_r_d_pc;
    }
    if (jacobians[1] != nullptr) {
        Eigen::Map<Eigen::Matrix<double, 2, 3, Eigen::RowMajor>> d_point(jacobians[1]);
        d_point = d_r_d_pc * R;
    }
    return true;
}

}  // namespace kuupvo::vo
