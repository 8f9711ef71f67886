#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "test/support/synthetic_views.hpp"
#include "vo/map/local_bundle_adjustment.hpp"

using kuupvo::Pose;
using kuupvo::test::rotation_error_deg;
using kuupvo::test::SyntheticViews;
namespace vo = kuupvo::vo;

namespace {

struct Scene {
    std::vector<Pose> T_w_c;  // truth
    std::vector<vo::KeyframeId> ids;
    std::vector<Eigen::Vector3d> points;
    std::vector<vo::PointId> point_ids;
};

/// Five keyframes moving forward with a slight turn; every point observed (with noise) by the keyframes that see it,
/// then the free poses and all points perturbed.
Scene build(SyntheticViews& views, vo::Map& map, int outlier_observations) {
    Scene s;
    s.points = views.box(300, {-6, -3, 4}, {6, 3, 16});
    for (int k = 0; k < 5; ++k) {
        s.T_w_c.emplace_back(Eigen::AngleAxisd(0.02 * k, Eigen::Vector3d::UnitY()).toRotationMatrix(),
                             Eigen::Vector3d(0.1 * k, 0.0, 0.5 * k));
        s.ids.push_back(map.add_keyframe(s.T_w_c.back()));
    }
    std::normal_distribution<double> jitter(0.0, 1.0);
    for (const auto& p : s.points) {
        const Eigen::Vector3d noisy =
            p + 0.5 * Eigen::Vector3d(jitter(views.rng()), jitter(views.rng()), jitter(views.rng()));
        const vo::PointId id = map.add_point(noisy);
        s.point_ids.push_back(id);
        for (int k = 0; k < 5; ++k) {
            Eigen::Vector3d b;
            if (views.observe(s.T_w_c[static_cast<std::size_t>(k)], p, 0.5, 60.0, b))
                map.add_observation(id, s.ids[static_cast<std::size_t>(k)], b);
        }
    }
    for (int i = 0; i < outlier_observations; ++i)
        map.add_observation(s.point_ids[static_cast<std::size_t>(i)], s.ids[4], views.random_bearing(30.0));
    for (int k = 2; k < 5; ++k) {
        const Pose wobble(
            Eigen::AngleAxisd(0.015, Eigen::Vector3d(jitter(views.rng()), 1, 0).normalized()).toRotationMatrix(),
            Eigen::Vector3d(0.05, -0.03, 0.05));
        map.keyframe(s.ids[static_cast<std::size_t>(k)])->T_w_c = wobble * s.T_w_c[static_cast<std::size_t>(k)];
    }
    return s;
}

double pose_error(const vo::Map& map, const Scene& s) {
    double sum = 0;
    for (std::size_t k = 0; k < s.ids.size(); ++k)
        sum += (map.keyframe(s.ids[k])->T_w_c.translation() - s.T_w_c[k].translation()).norm();
    return sum;
}

/// Median position error of the points that the adjustment refines.
double point_error(const vo::Map& map, const Scene& s) {
    std::vector<double> errors;
    for (std::size_t i = 0; i < s.points.size(); ++i) {
        const vo::MapPoint* p = map.point(s.point_ids[i]);
        if (!p || p->observations.size() < 2) continue;
        errors.push_back((p->p_w - s.points[i]).norm());
    }
    std::nth_element(errors.begin(), errors.begin() + static_cast<std::ptrdiff_t>(errors.size() / 2), errors.end());
    return errors[errors.size() / 2];
}

}  // namespace

TEST_CASE("local BA: perturbed poses and points are pulled back to the truth; the oldest two stay fixed") {
    SyntheticViews views(41);
    vo::Map map(7);
    const Scene s = build(views, map, 0);
    const double pose_before = pose_error(map, s), points_before = point_error(map, s);
    // The perturbation changes the window's path length, which hold_window_scale would keep (the next case).
    vo::BundleAdjustmentConfig config;
    config.hold_window_scale = false;
    const auto report = vo::adjust_local_window(map, config, views.focal_px());
    REQUIRE(report.ok());
    CHECK(report->keyframes == 5);
    CHECK(report->points > 200);
    CHECK(report->final_rms_px < report->initial_rms_px);
    CHECK(report->final_rms_px < 1.0);  // the observation noise is 0.5 px per axis
    CHECK(report->iterations >= 1);
    CHECK(report->iterations <= config.max_iterations);
    CHECK(pose_error(map, s) < 0.1 * pose_before);
    CHECK(point_error(map, s) < 0.3 * points_before);  // what is left is the depth noise of 0.5 px bearings
    for (int k = 0; k < 2; ++k) {
        const Pose& T = map.keyframe(s.ids[static_cast<std::size_t>(k)])->T_w_c;
        CHECK((T.translation() - s.T_w_c[static_cast<std::size_t>(k)].translation()).norm() < 1e-9);
    }
    const Pose& last = map.keyframe(s.ids[4])->T_w_c;
    CHECK(rotation_error_deg(last.rotation_matrix(), s.T_w_c[4].rotation_matrix()) < 0.05);
}

/// The length of the path through the scene's keyframes in the map.
double window_path_length(const vo::Map& map, const Scene& s) {
    double length = 0;
    for (std::size_t k = 1; k < s.ids.size(); ++k) {
        const Pose& a = map.keyframe(s.ids[k - 1])->T_w_c;
        const Pose& b = map.keyframe(s.ids[k])->T_w_c;
        length += (b.translation() - a.translation()).norm();
    }
    return length;
}

TEST_CASE("local BA: hold_window_scale keeps the window's scale when the fixed pair's baseline is off") {
    // The free poses agree with each other and with the points; the second fixed pose is 20 % too near the first,
    // so the fixed pair alone sets a scale the rest of the window does not have.
    for (const bool hold : {false, true}) {
        CAPTURE(hold);
        SyntheticViews views(43);
        vo::Map map(7);
        const Scene s = build(views, map, 0);
        for (std::size_t k = 2; k < 5; ++k) map.keyframe(s.ids[k])->T_w_c = s.T_w_c[k];
        map.keyframe(s.ids[1])->T_w_c =
            Pose(s.T_w_c[1].rotation(),
                 s.T_w_c[0].translation() + 0.8 * (s.T_w_c[1].translation() - s.T_w_c[0].translation()));
        const double before = window_path_length(map, s);
        vo::BundleAdjustmentConfig config;
        config.hold_window_scale = hold;
        const auto report = vo::adjust_local_window(map, config, views.focal_px());
        REQUIRE(report.ok());
        const double change = window_path_length(map, s) / before - 1;
        MESSAGE("window path length changed by " << 100 * change << " %");
        if (hold) {
            CHECK(std::abs(change) < 0.01);
        } else {
            CHECK(std::abs(change) > 0.05);
        }
    }
}

TEST_CASE("local BA: gross outlier observations are removed from the map") {
    SyntheticViews views(42);
    vo::Map map(7);
    build(views, map, 15);
    const auto report = vo::adjust_local_window(map, vo::BundleAdjustmentConfig{}, views.focal_px());
    REQUIRE(report.ok());
    CHECK(report->removed_observations >= 14);
    CHECK(report->removed_observations < 25);
    CHECK(report->final_rms_px < 1.5);
}

TEST_CASE("local BA: a map with nothing to adjust gives an empty report") {
    vo::Map map(7);
    map.add_keyframe(Pose());
    const auto report = vo::adjust_local_window(map, vo::BundleAdjustmentConfig{}, 500.0);
    REQUIRE(report.ok());
    CHECK(report->observations == 0);
}

TEST_CASE("local BA: a non-finite pose or point is an error naming it, and the map is left as it was") {
    for (const bool bad_pose : {true, false}) {
        CAPTURE(bad_pose);
        SyntheticViews views(44);
        vo::Map map(7);
        const Scene s = build(views, map, 0);
        const double nan = std::numeric_limits<double>::quiet_NaN();
        if (bad_pose) {
            map.keyframe(s.ids[3])->T_w_c = Pose(Eigen::Quaterniond::Identity(), Eigen::Vector3d(nan, 0, 0));
        } else {
            map.point(s.point_ids[7])->p_w.y() = nan;
        }
        const Pose last_before = map.keyframe(s.ids[4])->T_w_c;
        const Eigen::Vector3d point_before = map.point(s.point_ids[0])->p_w;
        const auto report = vo::adjust_local_window(map, vo::BundleAdjustmentConfig{}, views.focal_px());
        REQUIRE_FALSE(report.ok());
        CHECK(report.message().find(bad_pose ? "keyframe" : "point") != std::string::npos);
        CHECK(report.message().find("non-finite") != std::string::npos);
        CHECK((map.keyframe(s.ids[4])->T_w_c.translation() - last_before.translation()).norm() == 0.0);
        CHECK((map.point(s.point_ids[0])->p_w - point_before).norm() == 0.0);
    }
}
