#include <doctest/doctest.h>

#include "test/support/synthetic_views.hpp"
#include "vo/motion/bearing_geometry.hpp"
#include "vo/motion/two_view_initializer.hpp"

using kuupvo::Pose;
using kuupvo::test::direction_error_deg;
using kuupvo::test::rotation_error_deg;
using kuupvo::test::SyntheticViews;
namespace vo = kuupvo::vo;

namespace {

Eigen::Matrix3d yaw(double deg) {
    return Eigen::AngleAxisd(vo::deg_to_rad(deg), Eigen::Vector3d::UnitY()).toRotationMatrix();
}

struct Run {
    vo::TwoViewOutcome outcome;
    vo::TwoViewResult result;
    Pose T_cur_ref_true;
};

Run run_init(SyntheticViews& views, const std::vector<Eigen::Vector3d>& points, const Pose& T_w_cur, double noise_px,
             double half_fov_deg, double outliers, const vo::MotionConfig& config = {}) {
    std::vector<Eigen::Vector3d> ref, cur;
    views.pairs(points, Pose(), T_w_cur, noise_px, half_fov_deg, outliers, ref, cur);
    vo::TwoViewInitializer init(config, views.focal_px());
    Run run;
    run.outcome = init.initialise(ref, cur, run.result);
    run.T_cur_ref_true = T_w_cur.inverse();
    return run;
}

}  // namespace

TEST_CASE("two-view init: a general scene gives the essential model and the relative pose") {
    SyntheticViews views(1);
    const auto points = views.box(400, {-5, -3, 4}, {5, 3, 14});
    const Pose T_w_cur(yaw(4.0), Eigen::Vector3d(0.6, 0.05, 0.3));
    const Run run = run_init(views, points, T_w_cur, 0.5, 60.0, 0.1);
    REQUIRE(run.outcome == vo::TwoViewOutcome::initialised);
    CHECK(run.result.model == vo::TwoViewModel::essential);
    CHECK(rotation_error_deg(run.result.T_cur_ref.rotation_matrix(), run.T_cur_ref_true.rotation_matrix()) < 0.2);
    CHECK(direction_error_deg(run.result.T_cur_ref.translation(), run.T_cur_ref_true.translation()) < 2.0);
    CHECK(run.result.T_cur_ref.translation().norm() == doctest::Approx(1.0));
    CHECK(run.result.triangulated > 200);
}

TEST_CASE("two-view init: the reconstructed points match the scene up to the baseline scale") {
    SyntheticViews views(2);
    const auto points = views.box(300, {-5, -3, 4}, {5, 3, 14});
    const Pose T_w_cur(yaw(-3.0), Eigen::Vector3d(-0.8, 0.0, 0.2));
    std::vector<Eigen::Vector3d> ref, cur;
    std::vector<int> index;
    views.pairs(points, Pose(), T_w_cur, 0.3, 60.0, 0.0, ref, cur, &index);
    vo::TwoViewInitializer init(vo::MotionConfig{}, views.focal_px());
    vo::TwoViewResult result;
    REQUIRE(init.initialise(ref, cur, result) == vo::TwoViewOutcome::initialised);
    const double scale = T_w_cur.translation().norm();  // the map's unit is the first baseline
    std::vector<double> relative_errors;
    for (std::size_t i = 0; i < ref.size(); ++i) {
        if (!result.point_valid[i]) continue;
        const Eigen::Vector3d& truth = points[static_cast<std::size_t>(index[i])];
        relative_errors.push_back((scale * result.points_ref[i] - truth).norm() / truth.norm());
    }
    REQUIRE(relative_errors.size() > 150);
    CHECK(vo::median_in_place(relative_errors) < 0.02);
}

TEST_CASE("two-view init: where the preferred model fails, the other one initialises") {
    SyntheticViews views(1);
    const auto points = views.box(400, {-5, -3, 4}, {5, 3, 14});
    const Pose T_w_cur(yaw(4.0), Eigen::Vector3d(0.6, 0.05, 0.3));
    // A homography_ratio of 0 prefers the homography whatever the scores; in this deep box it explains too few
    // pairs, and the essential matrix takes over.
    vo::MotionConfig config;
    config.init.homography_ratio = 0.0;
    const Run run = run_init(views, points, T_w_cur, 0.5, 60.0, 0.1, config);
    REQUIRE(run.outcome == vo::TwoViewOutcome::initialised);
    CHECK(run.result.model == vo::TwoViewModel::essential);
    CHECK(rotation_error_deg(run.result.T_cur_ref.rotation_matrix(), run.T_cur_ref_true.rotation_matrix()) < 0.2);
    CHECK(direction_error_deg(run.result.T_cur_ref.translation(), run.T_cur_ref_true.translation()) < 2.0);
    CHECK(run.result.triangulated > 200);
}

TEST_CASE("two-view init: a wide fisheye field of view still initialises") {
    SyntheticViews views(3);
    const auto points = views.box(500, {-12, -4, -2}, {12, 4, 14});
    const Pose T_w_cur(yaw(6.0), Eigen::Vector3d(0.3, 0.0, 0.5));
    const Run run = run_init(views, points, T_w_cur, 0.5, 80.0, 0.15);
    REQUIRE(run.outcome == vo::TwoViewOutcome::initialised);
    CHECK(rotation_error_deg(run.result.T_cur_ref.rotation_matrix(), run.T_cur_ref_true.rotation_matrix()) < 0.2);
    CHECK(direction_error_deg(run.result.T_cur_ref.translation(), run.T_cur_ref_true.translation()) < 2.0);
}

TEST_CASE("two-view init: planar ground gives the homography model and the relative pose") {
    SyntheticViews views(4);
    // Ground 1.2 m below a camera that looks down by 30 degrees and moves forward.
    const auto points = views.ground(400, 1.2, 6.0, 1.0, 12.0);
    const Eigen::Matrix3d pitch_down =
        Eigen::AngleAxisd(vo::deg_to_rad(-30.0), Eigen::Vector3d::UnitX()).toRotationMatrix();
    const Pose T_w_ref(pitch_down, Eigen::Vector3d::Zero());
    const Pose T_w_cur(yaw(3.0) * pitch_down, Eigen::Vector3d(0.1, 0.0, 0.6));
    std::vector<Eigen::Vector3d> ref, cur;
    views.pairs(points, T_w_ref, T_w_cur, 0.5, 60.0, 0.1, ref, cur);
    // The homography is off by default (vo.motion.init.homography_ratio 1); config/kitti.json uses 0.45.
    vo::MotionConfig config;
    config.init.homography_ratio = 0.45;
    vo::TwoViewInitializer init(config, views.focal_px());
    vo::TwoViewResult result;
    REQUIRE(init.initialise(ref, cur, result) == vo::TwoViewOutcome::initialised);
    CHECK(result.model == vo::TwoViewModel::homography);
    CHECK(result.homography_score_ratio > 0.45);
    const Pose T_cur_ref_true = T_w_cur.inverse() * T_w_ref;
    CHECK(rotation_error_deg(result.T_cur_ref.rotation_matrix(), T_cur_ref_true.rotation_matrix()) < 0.3);
    CHECK(direction_error_deg(result.T_cur_ref.translation(), T_cur_ref_true.translation()) < 3.0);
}

TEST_CASE("two-view init: a camera that has not moved never initialises") {
    for (const double outliers : {0.0, 0.2, 0.5, 0.7}) {
        for (unsigned seed = 10; seed < 13; ++seed) {
            CAPTURE(outliers);
            CAPTURE(seed);
            SyntheticViews views(seed);
            const auto points = views.box(400, {-5, -3, 2}, {5, 3, 14});
            const Run run = run_init(views, points, Pose(), 1.0, 70.0, outliers);
            CHECK(run.outcome != vo::TwoViewOutcome::initialised);
            if (outliers < 0.5) CHECK(run.outcome == vo::TwoViewOutcome::not_enough_parallax);
        }
    }
}

TEST_CASE("two-view init: a pure rotation is not enough parallax") {
    SyntheticViews views(5);
    const auto points = views.box(400, {-8, -3, 2}, {8, 3, 14});
    const Run run = run_init(views, points, Pose(yaw(8.0), Eigen::Vector3d::Zero()), 0.5, 70.0, 0.1);
    CHECK(run.outcome == vo::TwoViewOutcome::not_enough_parallax);
    CHECK(run.result.parallax_deg < 0.2);
}

TEST_CASE("two-view init: too few matches is said so") {
    SyntheticViews views(6);
    const auto points = views.box(30, {-5, -3, 4}, {5, 3, 14});
    const Run run = run_init(views, points, Pose(yaw(2.0), Eigen::Vector3d(0.5, 0, 0)), 0.5, 60.0, 0.0);
    CHECK(run.outcome == vo::TwoViewOutcome::too_few_matches);
    CHECK(vo::outcome_name(run.outcome) == "too few matches");
}
