#include <doctest/doctest.h>

#include <random>

#include "vo/motion/bearing_geometry.hpp"
#include "vo/scale/ground_plane.hpp"
#include "vo/scale/robust_estimate.hpp"
#include "vo/scale/wheel_distance.hpp"

using namespace kuupvo;

namespace {

/// Points on the ground `height` below a camera pitched 15 degrees down (in its camera frame), all seen more than
/// 5 degrees below the horizon, a share of them lifted off it as boulders, and with `ridge` a few points above the
/// horizon.
std::vector<Eigen::Vector3d> ground_scene(double height, double boulder_share, int count, bool ridge = true) {
    const Eigen::Vector3d up = vo::camera_up(15);
    const Eigen::Vector3d forward(0, -std::sin(vo::deg_to_rad(15)), std::cos(vo::deg_to_rad(15)));
    const Eigen::Vector3d right = Eigen::Vector3d::UnitX();
    std::mt19937 random(3);
    std::uniform_real_distribution<double> uniform(0.0, 1.0);
    std::vector<Eigen::Vector3d> points;
    for (int i = 0; i < count; ++i) {
        const double along = 0.8 + 2.2 * uniform(random), across = -1.5 + 3 * uniform(random);
        double lift = uniform(random) < boulder_share ? 0.1 + 0.5 * uniform(random) : 0.0;
        points.push_back(along * forward + across * right + (lift - 1.0) * height * up);
    }
    if (ridge)
        for (int i = 0; i < 10; ++i) points.push_back(5 * forward + (1.0 + 0.1 * i) * up);
    return points;
}

}  // namespace

TEST_CASE("ground plane: the camera height in map units from ground points with a third of them on boulders") {
    vo::CameraHeightScaleConfig config;
    vo::GroundPlaneFitter fitter(config, 15);
    for (double height : {0.4, 2.5}) {  // any map unit
        const auto plane = fitter.fit(ground_scene(height, 0.3, 150));
        REQUIRE(plane);
        CHECK(plane->height == doctest::Approx(height).epsilon(0.005));
        CHECK(plane->normal_c.dot(vo::camera_up(15)) > std::cos(vo::deg_to_rad(0.5)));
        CHECK(plane->inliers >= 90);  // of about 105 on the ground
        // The ridge above the horizon is no candidate, nor are the boulder tops that rise within 5 degrees of it.
        CHECK(plane->candidates >= 120);
        CHECK(plane->candidates <= 150);
    }
}

TEST_CASE("ground plane: too few points or a plane tilted beyond max_tilt_deg give no measurement") {
    vo::CameraHeightScaleConfig config;
    vo::GroundPlaneFitter fitter(config, 15);
    CHECK_FALSE(fitter.fit(ground_scene(0.4, 0.0, 10)));
    // The same ground seen by a camera whose mount is said to look 45 degrees down: 30 degrees off.
    vo::GroundPlaneFitter wrong_mount(config, 45);
    CHECK_FALSE(wrong_mount.fit(ground_scene(0.4, 0.0, 150, false)));
}

TEST_CASE("wheel distance: interpolated between readings, extrapolated only up to the limit, old readings refused") {
    vo::WheelScaleConfig config;
    config.max_extrapolation_s = 0.5;
    vo::WheelDistanceHistory wheels(config);
    CHECK_FALSE(wheels.distance_at(Timestamp::from_seconds(1)));
    REQUIRE(wheels.add({Timestamp::from_seconds(1.0), 2.0}) == vo::WheelReading::taken);
    REQUIRE(wheels.add({Timestamp::from_seconds(2.0), 3.0}) == vo::WheelReading::taken);
    CHECK(wheels.add({Timestamp::from_seconds(2.0), 3.5}) == vo::WheelReading::not_newer);
    CHECK(wheels.add({Timestamp::from_seconds(3.0), std::nan("")}) == vo::WheelReading::not_finite);
    CHECK(wheels.rejected() == 2);
    CHECK(*wheels.distance_at(Timestamp::from_seconds(1.25)) == doctest::Approx(2.25));
    CHECK(*wheels.distance_at(Timestamp::from_seconds(2.4)) == doctest::Approx(3.4));
    CHECK_FALSE(wheels.distance_at(Timestamp::from_seconds(2.6)));
    CHECK_FALSE(wheels.distance_at(Timestamp::from_seconds(0.5)));
    REQUIRE(wheels.add({Timestamp::from_seconds(3.0), 3.0}) == vo::WheelReading::taken);
    wheels.forget_before(Timestamp::from_seconds(2.5));
    CHECK_FALSE(wheels.distance_at(Timestamp::from_seconds(1.5)));
    CHECK(*wheels.distance_at(Timestamp::from_seconds(2.5)) == doctest::Approx(3.0));
}

TEST_CASE("robust estimate: outliers beyond the median absolute deviations are left out") {
    const vo::RobustEstimate e = vo::robust_estimate({1.0, 1.01, 0.99, 1.02, 0.98, 2.0, 1.0, 0.2}, 3.0, 0.01);
    CHECK(e.inliers == 6);
    CHECK(e.outliers == 2);
    CHECK(e.value == doctest::Approx(1.0).epsilon(0.001));
    CHECK(e.relative_sigma == doctest::Approx(0.01));  // the floor: the spread's standard error is smaller
    CHECK(vo::robust_estimate({}, 3.0, 0.01).inliers == 0);
}
