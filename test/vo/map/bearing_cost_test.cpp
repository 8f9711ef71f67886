#include <doctest/doctest.h>

#include <random>

#include <Eigen/Geometry>

#include "vo/map/bearing_cost.hpp"
#include "vo/motion/bearing_geometry.hpp"

using kuupvo::Pose;
using kuupvo::vo::TangentBearingResidual;

namespace {

struct Evaluation {
    bool ok = false;
    Eigen::Vector2d residual = Eigen::Vector2d::Zero();
    Eigen::Matrix<double, 2, 6> d_camera = Eigen::Matrix<double, 2, 6>::Zero();
    Eigen::Matrix<double, 2, 3> d_point = Eigen::Matrix<double, 2, 3>::Zero();
};

Evaluation evaluate(const TangentBearingResidual& residual, const Pose& T_c_w, const Eigen::Vector3d& p_w) {
    Evaluation e;
    e.ok = residual.evaluate(T_c_w, p_w, e.residual, &e.d_camera, &e.d_point);
    return e;
}

}  // namespace

TEST_CASE(
    "bearing cost: the residual is the tangent-plane offset in pixels, and its Jacobians match central "
    "differences of a left camera update and of the point, near zero rotation and far from it") {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> uniform(-1.0, 1.0);
    const double focal = 500;
    for (const double angle : {0.0, 1e-7, 0.3, 2.5}) {
        for (int trial = 0; trial < 20; ++trial) {
            const Eigen::Vector3d axis = Eigen::Vector3d(uniform(rng), uniform(rng), uniform(rng)).normalized();
            const Eigen::Matrix3d R =
                angle > 0 ? Eigen::AngleAxisd(angle, axis).toRotationMatrix() : Eigen::Matrix3d::Identity();
            const Eigen::Vector3d t(uniform(rng), uniform(rng), uniform(rng));
            const Pose T_c_w(R, t);
            // A point 3-8 m in front of the camera, observed about a degree off where it is.
            const Eigen::Vector3d p_c(uniform(rng), uniform(rng), 5.5 + 2.5 * uniform(rng));
            const Eigen::Vector3d p_w = R.transpose() * (p_c - t);
            const Eigen::Vector3d observed =
                (p_c.normalized() + 0.02 * Eigen::Vector3d(uniform(rng), uniform(rng), 0)).normalized();
            const TangentBearingResidual residual(observed * 3.0, focal);  // any length
            const Evaluation at = evaluate(residual, T_c_w, p_w);
            REQUIRE(at.ok);
            // Its length: focal * sin(angle between the predicted and the observed bearing).
            const double off = std::asin(p_c.normalized().cross(observed).norm());
            CHECK(at.residual.norm() == doctest::Approx(focal * std::sin(off)).epsilon(1e-9));

            const double h = 1e-6;
            for (int k = 0; k < 9; ++k) {
                Eigen::Matrix<double, 6, 1> camera_step = Eigen::Matrix<double, 6, 1>::Zero();
                Eigen::Vector3d point_step = Eigen::Vector3d::Zero();
                if (k < 6) {
                    camera_step(k) = h;
                } else {
                    point_step(k - 6) = h;
                }
                const Evaluation plus =
                    evaluate(residual, kuupvo::vo::exp_se3_left(camera_step, T_c_w), p_w + point_step);
                const Evaluation minus =
                    evaluate(residual, kuupvo::vo::exp_se3_left(-camera_step, T_c_w), p_w - point_step);
                const Eigen::Vector2d numeric = (plus.residual - minus.residual) / (2 * h);
                const Eigen::Vector2d analytic =
                    k < 6 ? Eigen::Vector2d(at.d_camera.col(k)) : Eigen::Vector2d(at.d_point.col(k - 6));
                INFO("angle ", angle, ", parameter ", k);
                CHECK((numeric - analytic).norm() <= 1e-4 * (1 + analytic.norm()));
            }
        }
    }
}

TEST_CASE("bearing cost: a point at the camera centre or 90 degrees or more off the observation is rejected") {
    const TangentBearingResidual residual(Eigen::Vector3d::UnitZ(), 500);
    const Pose camera;
    CHECK(evaluate(residual, camera, {0, 0, 0}).ok == false);
    CHECK(evaluate(residual, camera, {1, 0, 0}).ok == false);
    CHECK(evaluate(residual, camera, {0, 0, -2}).ok == false);
    const Evaluation ahead = evaluate(residual, camera, {0, 0, 2});
    CHECK(ahead.ok);
    CHECK(ahead.residual.norm() == doctest::Approx(0.0));
}
