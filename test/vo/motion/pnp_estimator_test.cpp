#include <doctest/doctest.h>

#include "test/support/synthetic_views.hpp"
#include "vo/motion/bearing_geometry.hpp"
#include "vo/motion/pnp_estimator.hpp"

using kuupvo::Pose;
using kuupvo::test::rotation_error_deg;
using kuupvo::test::SyntheticViews;
namespace vo = kuupvo::vo;

namespace {

struct Observed {
    std::vector<Eigen::Vector3d> points_w, bearings;
    std::vector<unsigned char> is_outlier;
};

Observed observe(SyntheticViews& views, const std::vector<Eigen::Vector3d>& points, const Pose& T_w_c,
                 double half_fov_deg, double outlier_share) {
    Observed o;
    std::uniform_real_distribution<double> u(0, 1);
    for (const auto& p : points) {
        Eigen::Vector3d b;
        if (!views.observe(T_w_c, p, 0.5, half_fov_deg, b)) continue;
        const bool outlier = u(views.rng()) < outlier_share;
        o.points_w.push_back(p);
        o.bearings.push_back(outlier ? views.random_bearing(half_fov_deg) : b);
        o.is_outlier.push_back(outlier ? 1 : 0);
    }
    return o;
}

}  // namespace

TEST_CASE("pnp: recovers a known pose under 30% outliers") {
    SyntheticViews views(31);
    const auto points = views.box(400, {-6, -3, 2}, {6, 3, 15});
    const Pose T_w_c(Eigen::AngleAxisd(0.2, Eigen::Vector3d(0.1, 1, 0).normalized()).toRotationMatrix(),
                     Eigen::Vector3d(0.7, -0.2, 1.1));
    const Observed o = observe(views, points, T_w_c, 60.0, 0.3);
    REQUIRE(o.points_w.size() > 150);
    vo::PnpEstimator pnp(vo::PnpConfig{}, views.focal_px());
    vo::PnpResult result;
    REQUIRE(pnp.estimate(o.points_w, o.bearings, nullptr, result));
    const Pose T_w_c_est = result.T_c_w.inverse();
    CHECK(rotation_error_deg(T_w_c_est.rotation_matrix(), T_w_c.rotation_matrix()) < 0.1);
    CHECK((T_w_c_est.translation() - T_w_c.translation()).norm() < 0.02);
    CHECK(result.rms_error_px < 1.0);
    int wrong = 0;
    for (std::size_t i = 0; i < o.points_w.size(); ++i) wrong += (result.inlier_mask[i] == o.is_outlier[i]) ? 1 : 0;
    CHECK(wrong < static_cast<int>(0.03 * o.points_w.size()));  // outliers rejected, inliers kept
}

TEST_CASE("pnp: bearings beyond 90 degrees of a fisheye take part in the refinement") {
    SyntheticViews views(32);
    const auto points = views.box(600, {-10, -4, -6}, {10, 4, 15});
    const Pose T_w_c(Eigen::AngleAxisd(-0.3, Eigen::Vector3d::UnitY()).toRotationMatrix(),
                     Eigen::Vector3d(0.4, 0, 0.5));
    const Observed o = observe(views, points, T_w_c, 100.0, 0.2);
    vo::PnpEstimator pnp(vo::PnpConfig{}, views.focal_px());
    vo::PnpResult result;
    REQUIRE(pnp.estimate(o.points_w, o.bearings, nullptr, result));
    int wide_inliers = 0;
    for (std::size_t i = 0; i < o.points_w.size(); ++i)
        if (result.inlier_mask[i] && o.bearings[i].z() < 0) ++wide_inliers;
    CHECK(wide_inliers > 10);
    const Pose T_w_c_est = result.T_c_w.inverse();
    CHECK(rotation_error_deg(T_w_c_est.rotation_matrix(), T_w_c.rotation_matrix()) < 0.1);
    CHECK((T_w_c_est.translation() - T_w_c.translation()).norm() < 0.02);
}

TEST_CASE("pnp: a prior pose is refined to the true pose") {
    SyntheticViews views(33);
    const auto points = views.box(200, {-6, -3, 2}, {6, 3, 15});
    const Pose T_w_c(Eigen::Matrix3d::Identity(), Eigen::Vector3d(0.2, 0.0, 0.4));
    const Observed o = observe(views, points, T_w_c, 60.0, 0.1);
    const Pose prior =
        (Pose(Eigen::AngleAxisd(0.02, Eigen::Vector3d::UnitY()).toRotationMatrix(), Eigen::Vector3d(0.05, 0.0, -0.05)) *
         T_w_c)
            .inverse();
    vo::PnpEstimator pnp(vo::PnpConfig{}, views.focal_px());
    vo::PnpResult result;
    REQUIRE(pnp.estimate(o.points_w, o.bearings, &prior, result));
    CHECK((result.T_c_w.inverse().translation() - T_w_c.translation()).norm() < 0.02);
}

TEST_CASE("pnp: a prediction that nearly every pair agrees with is taken without RANSAC") {
    SyntheticViews views(34);
    const auto points = views.box(300, {-6, -3, 2}, {6, 3, 15});
    const Pose T_w_c(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY()).toRotationMatrix(), Eigen::Vector3d(0.3, 0, 0.6));
    const Observed o = observe(views, points, T_w_c, 60.0, 0.02);
    // A prediction one frame's motion off (1 degree, 3 cm).
    const Pose near =
        (Pose(Eigen::AngleAxisd(0.017, Eigen::Vector3d::UnitX()).toRotationMatrix(), Eigen::Vector3d(0.03, 0.0, 0.0)) *
         T_w_c)
            .inverse();
    vo::PnpConfig config;
    vo::PnpResult result;
    SUBCASE("at the default share") {
        vo::PnpEstimator pnp(config, views.focal_px());
        REQUIRE(pnp.estimate(o.points_w, o.bearings, &near, result));
        CHECK_FALSE(result.ransac);
    }
    SUBCASE("at a share of 1, which the outliers deny") {
        config.prior_min_inlier_ratio = 1.0;
        vo::PnpEstimator pnp(config, views.focal_px());
        REQUIRE(pnp.estimate(o.points_w, o.bearings, &near, result));
        CHECK(result.ransac);
    }
    const Pose T_w_c_est = result.T_c_w.inverse();
    CHECK(rotation_error_deg(T_w_c_est.rotation_matrix(), T_w_c.rotation_matrix()) < 0.1);
    CHECK((T_w_c_est.translation() - T_w_c.translation()).norm() < 0.02);
    int wrong = 0;
    for (std::size_t i = 0; i < o.points_w.size(); ++i) wrong += (result.inlier_mask[i] == o.is_outlier[i]) ? 1 : 0;
    CHECK(wrong < static_cast<int>(0.03 * o.points_w.size()));
}

TEST_CASE("pnp: a prediction far off after a jolt leaves the pose to RANSAC") {
    SyntheticViews views(35);
    const auto points = views.box(300, {-6, -3, 2}, {6, 3, 15});
    const Pose T_w_c(Eigen::Matrix3d::Identity(), Eigen::Vector3d(-0.2, 0.1, 0.5));
    const Observed o = observe(views, points, T_w_c, 60.0, 0.2);
    const Pose jolted =
        (Pose(Eigen::AngleAxisd(0.35, Eigen::Vector3d::UnitZ()).toRotationMatrix(), Eigen::Vector3d(0.5, -0.3, 0.4)) *
         T_w_c)
            .inverse();
    vo::PnpEstimator pnp(vo::PnpConfig{}, views.focal_px());
    vo::PnpResult result;
    REQUIRE(pnp.estimate(o.points_w, o.bearings, &jolted, result));
    CHECK(result.ransac);
    const Pose T_w_c_est = result.T_c_w.inverse();
    CHECK(rotation_error_deg(T_w_c_est.rotation_matrix(), T_w_c.rotation_matrix()) < 0.1);
    CHECK((T_w_c_est.translation() - T_w_c.translation()).norm() < 0.02);
}

TEST_CASE("pnp: too few correspondences fail cleanly") {
    vo::PnpEstimator pnp(vo::PnpConfig{}, 500.0);
    vo::PnpResult result;
    const std::vector<Eigen::Vector3d> points(5, Eigen::Vector3d(0, 0, 5)), bearings(5, Eigen::Vector3d::UnitZ());
    CHECK_FALSE(pnp.estimate(points, bearings, nullptr, result));
    CHECK_FALSE(result.ok);
}
