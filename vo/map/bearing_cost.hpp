#pragma once
// The bundle adjustment's residual of one observation, with its Jacobians written out: the predicted bearing's
// offset from the observed one in the observed bearing's tangent plane, times the focal length (pixels near the
// image centre). Two components, not the three of a chord: Ceres's Schur eliminator has code specialised for
// 2-residual, 3-point, 6-camera blocks and falls back to a general one otherwise; and the analytic Jacobians spare
// the automatic differentiation's dual numbers. Near the optimum the two residuals agree to second order in the angle.
#include <ceres/sized_cost_function.h>

#include <Eigen/Core>

namespace kuupvo::vo {

/// Camera parameters: angle-axis of R_c_w (3), then t_c_w (3). Point: p_w (3).
class TangentBearingCost final : public ceres::SizedCostFunction<2, 6, 3> {
public:
    /// `bearing`: the observed direction (any length but zero).
    TangentBearingCost(const Eigen::Vector3d& bearing, double focal_px);

    /// False where the point sits at the camera centre or 90 degrees or more off the observed direction, where the
    /// tangent-plane offset no longer grows with the error (Ceres then rejects the step).
    bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

private:
    Eigen::Vector3d bearing_;
    Eigen::Matrix<double, 2, 3> tangent_;  // rows: an orthonormal basis of the plane normal to bearing_
    double focal_px_;
};

}  // namespace kuupvo::vo
