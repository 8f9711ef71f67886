#include <doctest/doctest.h>

#include <array>
#include <random>

#include <Eigen/Geometry>

#include "vo/map/bearing_cost.hpp"

using kuupvo::vo::TangentBearingCost;

namespace {

struct Evaluation {
    bool ok = false;
    Eigen::Vector2d residual = Eigen::Vector2d::Zero();
    Eigen::Matrix<double, 2, 6, Eigen::RowMajor> d_camera = Eigen::Matrix<double, 2, 6, Eigen::RowMajor>::Zero();
    Eigen::Matrix<double, 2, 3, Eigen::RowMajor> d_point = Eigen::Matrix<double, 2, 3, Eigen::RowMajor>::Zero();
};

Evaluation evaluate(const TangentBearingCost& cost, const std::array<double, 6>& camera,
                    const std::array<double, 3>& point) {
    Evaluation e;
    const double* parameters[] = {camera.data(), point.data()};
    double* jacobians[] = {e.d_camera.data(), e.d_point.data()};
    e.ok = cost.Evaluate(parameters, e.residual.data(), jacobians);
    return e;
}

}  // namespace

TEST_CASE("bearing cost: the residual is the tangent-plane offset in pixels, and its Jacobians match central "
          "differences, near zero rotation and far from it") {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> uniform(-1.0, 1.0);
    const double focal = 500;
    for (const double angle : {0.0, 1e-7, 0.3, 2.5}) {
        for (int trial = 0; trial < 20; ++trial) {
            const Eigen::Vector3d axis = Eigen::Vector3d(uniform(rng), uniform(rng), uniform(rng)).normalized();
            const Eigen::Vector3d w = angle * axis;
            const std::array<double, 6> camera{w.x(), w.y(), w.z(), uniform(rng), uniform(rng), uniform(rng)};
            const Eigen::Matrix3d R =
                angle > 0 ? Eigen::AngleAxisd(angle, axis).toRotationMatrix() : Eigen::Matrix3d::Identity();
            const Eigen::Vector3d t(camera[3], camera[4], camera[5]);
            // A point 3-8 m in front of the camera, observed about a degree off where it is.
            const Eigen::Vector3d p_c(uniform(rng), uniform(rng), 5.5 + 2.5 * uniform(rng));
            const Eigen::Vector3d p_w = R.transpose() * (p_c - t);
            const Eigen::Vector3d observed = (p_c.normalized() + 0.02 * Eigen::Vector3d(uniform(rng), uniform(rng), 0)).normalized();
            const TangentBearingCost cost(observed * 3.0, focal);  // any length
            const std::array<double, 3> point{p_w.x(), p_w.y(), p_w.z()};
            const Evaluation at = evaluate(cost, camera, point);
            REQUIRE(at.ok);
            // Its length: focal * sin(angle between the predicted and the observed bearing).
            const double off = std::asin(p_c.normalized().cross(observed).norm());
            CHECK(at.residual.norm() == doctest::Approx(focal * std::sin(off)).epsilon(1e-9));

            const double h = 1e-6;
            for (int k = 0; k < 9; ++k) {
                std::array<double, 6> c_plus = camera, c_minus = camera;
                std::array<double, 3> p_plus = point, p_minus = point;
                if (k < 6) {
                    c_plus[static_cast<std::size_t>(k)] += h;
                    c_minus[static_cast<std::size_t>(k)] -= h;
                } else {
                    p_plus[static_cast<std::size_t>(k - 6)] += h;
                    p_minus[static_cast<std::size_t>(k - 6)] -= h;
                }
                const Eigen::Vector2d numeric =
                    (evaluate(cost, c_plus, p_plus).residual - evaluate(cost, c_minus, p_minus).residual) / (2 * h);
                const Eigen::Vector2d analytic = k < 6 ? Eigen::Vector2d(at.d_camera.col(k)) : Eigen::Vector2d(at.d_point.col(k - 6));
                INFO("angle ", angle, ", parameter ", k);
                CHECK((numeric - analytic).norm() <= 1e-4 * (1 + analytic.norm()));
            }
        }
    }
}

TEST_CASE("bearing cost: a point at the camera centre or 90 degrees or more off the observation is rejected") {
    const TangentBearingCost cost(Eigen::Vector3d::UnitZ(), 500);
    const std::array<double, 6> camera{0, 0, 0, 0, 0, 0};
    CHECK(evaluate(cost, camera, {0, 0, 0}).ok == false);
    CHECK(evaluate(cost, camera, {1, 0, 0}).ok == false);
    CHECK(evaluate(cost, camera, {0, 0, -2}).ok == false);
    const Evaluation ahead = evaluate(cost, camera, {0, 0, 2});
    CHECK(ahead.ok);
    CHECK(ahead.residual.norm() == doctest::Approx(0.0));
}
