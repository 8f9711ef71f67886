#include "vo/map/bearing_cost.hpp"

#include <cmath>

#include "vo/motion/bearing_geometry.hpp"

namespace kuupvo::vo {

TangentBearingResidual::TangentBearingResidual(const Eigen::Vector3d& bearing, double focal_px)
    : bearing_(bearing.normalized()), focal_px_(focal_px) {
    // Any unit vector not along the bearing, crossed with it, starts the basis.
    const Eigen::Vector3d helper = std::abs(bearing_.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
    const Eigen::Vector3d u = bearing_.cross(helper).normalized();
    const Eigen::Vector3d v = bearing_.cross(u);
    tangent_.row(0) = u.transpose();
    tangent_.row(1) = v.transpose();
}

bool TangentBearingResidual::evaluate(const Pose& T_c_w, const Eigen::Vector3d& p_w, Eigen::Vector2d& residual,
                                      Eigen::Matrix<double, 2, 6>* d_camera,
                                      Eigen::Matrix<double, 2, 3>* d_point) const {
    const Eigen::Vector3d p_c = T_c_w * p_w;
    const double depth = p_c.norm();
    if (!(depth > 1e-9)) return false;
    const Eigen::Vector3d f = p_c / depth;
    if (!(f.dot(bearing_) > 0)) return false;
    residual = focal_px_ * (tangent_ * f);
    if (d_camera == nullptr && d_point == nullptr) return true;
    // d residual / d p_c = focal * T (I - f f^T) / |p_c|.
    const Eigen::Matrix<double, 2, 3> d_r_d_pc = (focal_px_ / depth) * (tangent_ - (tangent_ * f) * f.transpose());
    if (d_camera != nullptr) {
        // p_c -> exp([w]x) p_c + v: d p_c / d w = -[p_c]x, d p_c / d v = I.
        d_camera->leftCols<3>() = -d_r_d_pc * skew(p_c);
        d_camera->rightCols<3>() = d_r_d_pc;
    }
    if (d_point != nullptr) *d_point = d_r_d_pc * T_c_w.rotation_matrix();
    return true;
}

}  // namespace kuupvo::vo
