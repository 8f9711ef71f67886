#include <doctest/doctest.h>

#include "vo/motion/bearing_geometry.hpp"

using kuupvo::Pose;
namespace vo = kuupvo::vo;

namespace {
Eigen::Vector3d bearing_of(const Pose& T_w_c, const Eigen::Vector3d& p_w) {
    return (T_w_c.inverse() * p_w).normalized();
}
}  // namespace

TEST_CASE("triangulation: a point seen from two poses is recovered and passes the checks") {
    const Pose T_w_a;
    const Pose T_w_b(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY()).toRotationMatrix(), Eigen::Vector3d(1, 0, 0));
    const Eigen::Vector3d p_w(0.5, 0.3, 6.0);
    const vo::TriangulatedPoint p =
        vo::triangulate(T_w_a, T_w_b, bearing_of(T_w_a, p_w), bearing_of(T_w_b, p_w), vo::TriangulationConfig{}, 500);
    CHECK(p.check == vo::TriangulationCheck::ok);
    CHECK((p.p_w - p_w).norm() < 1e-9);
    CHECK(vo::rad_to_deg(p.ray_angle_rad) == doctest::Approx(9.5).epsilon(0.05));
}

TEST_CASE("triangulation: each check rejects what it is for") {
    const vo::TriangulationConfig config;  // 1 degree, 2 px
    const Pose T_w_a;
    const Pose T_w_b(Eigen::Matrix3d::Identity(), Eigen::Vector3d(1, 0, 0));
    const Eigen::Vector3d p_w(0.5, 0.0, 5.0);
    const Eigen::Vector3d a = bearing_of(T_w_a, p_w), b = bearing_of(T_w_b, p_w);

    SUBCASE("same centre: parallel rays") {
        CHECK(vo::triangulate(T_w_a, T_w_a, a, a, config, 500).check == vo::TriangulationCheck::parallel_rays);
    }
    SUBCASE("diverging rays, which meet behind the cameras") {
        const Eigen::Vector3d left = Eigen::Vector3d(-0.1, 0, 1).normalized(),
                              right = Eigen::Vector3d(0.1, 0, 1).normalized();
        CHECK(vo::triangulate(T_w_a, T_w_b, left, right, config, 500).check == vo::TriangulationCheck::behind_camera);
    }
    SUBCASE("a far point: too small a ray angle") {
        const Eigen::Vector3d far(0.5, 0.0, 200.0);
        CHECK(vo::triangulate(T_w_a, T_w_b, bearing_of(T_w_a, far), bearing_of(T_w_b, far), config, 500).check ==
              vo::TriangulationCheck::low_angle);
    }
    SUBCASE("rays that miss each other: too large an error") {
        const Eigen::Vector3d skewed = (b + Eigen::Vector3d(0, 0.05, 0)).normalized();
        CHECK(vo::triangulate(T_w_a, T_w_b, a, skewed, config, 500).check == vo::TriangulationCheck::high_error);
    }
}

TEST_CASE("inverse_depth_along: a point's inverse depth from two views, and where a third sees it") {
    // Camera b is a's pose moved forward and turned; T_a_b maps b's coordinates into a's.
    const Pose T_w_a;
    const Pose T_w_b(Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitY()).toRotationMatrix(), Eigen::Vector3d(0.1, 0, 1));
    const Pose T_a_b = T_w_a.inverse() * T_w_b;
    const Eigen::Vector3d p_w(2.0, -0.5, 8.0);
    const Eigen::Vector3d p_b = T_w_b.inverse() * p_w;
    const double rho = vo::inverse_depth_along(T_a_b, bearing_of(T_w_a, p_w), bearing_of(T_w_b, p_w));
    CHECK(rho == doctest::Approx(1.0 / p_b.norm()).epsilon(1e-9));

    // A third camera further on: R_c_b * bearing_b + rho * t_c_b points at the point.
    const Pose T_w_c(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY()).toRotationMatrix(), Eigen::Vector3d(0.2, 0, 2));
    const Pose T_c_b = T_w_c.inverse() * T_w_b;
    const Eigen::Vector3d seen = T_c_b.rotation_matrix() * bearing_of(T_w_b, p_w) + rho * T_c_b.translation();
    CHECK(vo::angle_between(seen, T_w_c.inverse() * p_w) < 1e-9);

    SUBCASE("a pure rotation gives no depth: 0, a point at infinity") {
        const Pose turned(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()).toRotationMatrix(), Eigen::Vector3d::Zero());
        CHECK(vo::inverse_depth_along(turned, bearing_of(T_w_a, p_w), bearing_of(turned, p_w)) == 0.0);
    }
    SUBCASE("a point on the line of motion: its depth is not seen, 0") {
        const Eigen::Vector3d ahead(0.5, 0, 5.0);
        const Pose moved(Eigen::Matrix3d::Identity(), ahead.normalized());
        CHECK(vo::inverse_depth_along(moved, bearing_of(T_w_a, ahead), bearing_of(moved, ahead)) == 0.0);
    }
    SUBCASE("rays that would meet behind the cameras: never negative") {
        const Pose sideways(Eigen::Matrix3d::Identity(), Eigen::Vector3d(1, 0, 0));
        const Eigen::Vector3d left = Eigen::Vector3d(-0.1, 0, 1).normalized();
        const Eigen::Vector3d right = Eigen::Vector3d(0.1, 0, 1).normalized();
        CHECK(vo::inverse_depth_along(sideways, left, right) == 0.0);
    }
}

TEST_CASE("fit_rotation: recovers a rotation from two pairs and honours the selection") {
    const Eigen::Matrix3d R = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    const std::vector<Eigen::Vector3d> from{Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                                            Eigen::Vector3d::UnitZ()};
    std::vector<Eigen::Vector3d> to{R * from[0], R * from[1], -Eigen::Vector3d::UnitX()};
    CHECK((vo::fit_rotation(from, to, {1, 1, 0}) - R).norm() < 1e-12);
    CHECK((vo::fit_rotation(from, to, {}) - R).norm() > 0.1);
}

TEST_CASE("median_in_place") {
    std::vector<double> v{5, 1, 4, 2, 3};
    CHECK(vo::median_in_place(v) == 3);
    std::vector<double> empty;
    CHECK(vo::median_in_place(empty) == 0);
}
