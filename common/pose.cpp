#include "common/pose.hpp"

#include <cmath>

namespace kuupvo {
namespace {
Eigen::Quaterniond canonical(Eigen::Quaterniond q) {
    q.normalize();
    if (q.w() < 0) q.coeffs() = -q.coeffs();
    return q;
}
}  // namespace

Pose::Pose(const Eigen::Quaterniond& rotation, const Eigen::Vector3d& translation)
    : q_(canonical(rotation)), t_(translation) {}

Pose::Pose(const Eigen::Matrix3d& rotation, const Eigen::Vector3d& translation) : t_(translation) {
    // Project onto SO(3) so that rounded text input (KITTI files hold 6-9 digits) still gives a rotation.
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(rotation, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d R = svd.matrixU() * svd.matrixV().transpose();
    if (R.determinant() < 0) {
        Eigen::Matrix3d U = svd.matrixU();
        U.col(2) = -U.col(2);
        R = U * svd.matrixV().transpose();
    }
    q_ = canonical(Eigen::Quaterniond(R));
}

Pose Pose::from_matrix(const Eigen::Matrix<double, 3, 4>& Rt) {
    return Pose(Eigen::Matrix3d(Rt.leftCols<3>()), Eigen::Vector3d(Rt.col(3)));
}

Eigen::Matrix4d Pose::matrix() const {
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    m.topLeftCorner<3, 3>() = rotation_matrix();
    m.topRightCorner<3, 1>() = t_;
    return m;
}

Eigen::Matrix<double, 3, 4> Pose::matrix3x4() const { return matrix().topRows<3>(); }

Pose Pose::inverse() const {
    const Eigen::Quaterniond qi = q_.conjugate();
    return Pose(qi, -(qi * t_));
}

Pose Pose::operator*(const Pose& other) const { return Pose(q_ * other.q_, q_ * other.t_ + t_); }

double Pose::rotation_angle() const { return 2.0 * std::atan2(q_.vec().norm(), std::abs(q_.w())); }

Pose Pose::interpolate(const Pose& a, const Pose& b, double s) {
    return Pose(a.q_.slerp(s, b.q_), (1.0 - s) * a.t_ + s * b.t_);
}

}  // namespace kuupvo
