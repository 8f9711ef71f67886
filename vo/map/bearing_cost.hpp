#pragma once
// The bundle adjustment's residual of one observation, with its Jacobians written out: the predicted bearing's
// offset from the observed one in the observed bearing's tangent plane, times the focal length (pixels near the
// image centre). Near the optimum it agrees with the angle between the two bearings to second order.
#include <Eigen/Core>

#include "common/pose.hpp"

namespace kuupvo::vo {

class TangentBearingResidual {
public:
    /// `bearing`: the observed direction (any length but zero).
    TangentBearingResidual(const Eigen::Vector3d& bearing, double focal_px);

    /// The residual of point `p_w` seen from T_c_w, and where asked for, its derivatives by a left perturbation of
    /// the camera, T_c_w -> (exp([w]x), v) * T_c_w with (w, v) the six columns, and by p_w. False where the point
    /// sits at the camera centre or 90 degrees or more off the observed direction, where the tangent-plane offset no
    /// longer grows with the error.
    bool evaluate(const Pose& T_c_w, const Eigen::Vector3d& p_w, Eigen::Vector2d& residual,
                  Eigen::Matrix<double, 2, 6>* d_camera = nullptr,
                  Eigen::Matrix<double, 2, 3>* d_point = nullptr) const;

private:
    Eigen::Vector3d bearing_;
    Eigen::Matrix<double, 2, 3> tangent_;  // rows: an orthonormal basis of the plane normal to bearing_
    double focal_px_;
};

}  // namespace kuupvo::vo
