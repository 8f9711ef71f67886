#include <doctest/doctest.h>

#include "daemon/lcm_messages.hpp"
#include "daemon/loop_status.hpp"

using namespace kuupvo;

namespace {
vo::Odometry tracked_frame() {
    vo::Odometry odometry;
    odometry.capture_time = Timestamp::from_ns(1'700'000'123'456'789);
    odometry.sequence = 4711;
    odometry.state = vo::TrackingState::tracking;
    odometry.has_pose = true;
    odometry.T_w_c =
        Pose(Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY())), Eigen::Vector3d(1.5, -2.25, 3.0));
    odometry.reset_counter = 2;
    odometry.keyframe = true;
    odometry.inliers = 321;
    odometry.quality = 0.75;
    return odometry;
}
}  // namespace

TEST_CASE("lcm messages: a frame's pose in VO units, its state, reset counter and support") {
    const vo::Odometry odometry = tracked_frame();
    const kuupvo::pose_t pose = daemon::pose_message(odometry, Timestamp::from_ns(1'700'000'133'000'999));
    CHECK(pose.capture_time_us == 1'700'000'123'456);
    CHECK(pose.publish_time_us == 1'700'000'133'000);
    CHECK(pose.frame_sequence == 4711);
    CHECK(pose.position[0] == 1.5);
    CHECK(pose.position[1] == -2.25);
    CHECK(pose.position[2] == 3.0);
    const Eigen::Quaterniond& q = odometry.T_w_c.rotation();
    CHECK(pose.orientation[0] == q.w());
    CHECK(pose.orientation[2] == q.y());
    CHECK(int{pose.tracking_state} == int{kuupvo::pose_t::STATE_TRACKING});
    CHECK_FALSE(pose.scale_is_metric);
    CHECK(pose.reset_counter == 2);
    CHECK(pose.is_keyframe);
    CHECK(pose.inlier_count == 321);
    CHECK(pose.quality == 0.75f);
}

TEST_CASE("lcm messages: an orientation before the map goes out as STATE_ORIENTATION_ONLY, in VO_STATUS too") {
    vo::Odometry odometry = tracked_frame();
    odometry.state = vo::TrackingState::orientation_only;
    odometry.rotation_only = true;
    const kuupvo::pose_t pose = daemon::pose_message(odometry, Timestamp{});
    CHECK(int{pose.tracking_state} == int{kuupvo::pose_t::STATE_ORIENTATION_ONLY});
    CHECK(pose.orientation[0] == odometry.T_w_c.rotation().w());
    CHECK(daemon::daemon_state(vo::TrackingState::orientation_only, capture::CameraLink::streaming) ==
          daemon::DaemonState::orientation_only);
    kuupvo::status_t status{};
    status.state = static_cast<std::int8_t>(daemon::DaemonState::orientation_only);
    CHECK(daemon::status_line(status, 20.0).rfind("orientation only (no map yet)", 0) == 0);
    status.state = 99;  // from a newer sender
    CHECK(daemon::status_line(status, 20.0).rfind("unknown", 0) == 0);
}

TEST_CASE("lcm messages: with the scale stage the metric pose goes out, initialising while it awaits a scale") {
    vo::Odometry odometry = tracked_frame();
    vo::MetricOdometry metric;
    metric.has_pose = true;
    metric.T_w_c = Pose(odometry.T_w_c.rotation(), Eigen::Vector3d(0.06, -0.09, 0.12));
    metric.scale_is_metric = true;
    odometry.metric = metric;
    kuupvo::pose_t pose = daemon::pose_message(odometry, Timestamp{});
    CHECK(pose.position[0] == 0.06);
    CHECK(pose.position[2] == 0.12);
    CHECK(pose.scale_is_metric);
    CHECK(int{pose.tracking_state} == int{kuupvo::pose_t::STATE_TRACKING});

    odometry.metric->awaiting_scale = true;
    odometry.metric->has_pose = false;
    odometry.metric->scale_is_metric = false;
    pose = daemon::pose_message(odometry, Timestamp{});
    CHECK(int{pose.tracking_state} == int{kuupvo::pose_t::STATE_INITIALISING});
    CHECK_FALSE(pose.scale_is_metric);
    const vo::OutputPose out = vo::output_pose(odometry);
    CHECK_FALSE(out.has_pose);
    CHECK(out.state == vo::TrackingState::initialising);
}

TEST_CASE("lcm messages: the scale stage in VO_STATUS and VO_SLIP, an unknown sigma as 1e30") {
    vo::MetricOdometry metric;
    metric.metres_per_unit = 0.0408;
    metric.relative_sigma = 0.0095;
    metric.scale_is_metric = true;
    metric.source = vo::ScaleSource::fused;
    metric.height_measurements = 10;
    metric.wheel_measurements = 8;
    metric.held_s = 3.25;
    metric.slip.known = true;
    metric.slip.ratio = 0.52;
    metric.slip.slipping = true;
    metric.slip.wheel_distance_m = 1.25;
    metric.slip.visual_distance_m = 0.6;
    metric.wheel_readings_rejected = 17;
    metric.sources_disagree = true;
    metric.scale_disagreements = 2;
    kuupvo::status_t status{};
    daemon::set_scale_fields(metric, status);
    CHECK(status.scale_is_metric);
    CHECK(status.metres_per_vo_unit == 0.0408);
    CHECK(status.scale_relative_sigma == doctest::Approx(0.0095));
    CHECK(int{status.scale_source} == int{kuupvo::status_t::SCALE_SOURCE_FUSED});
    CHECK(status.scale_height_measurements == 10);
    CHECK(status.scale_wheel_measurements == 8);
    CHECK(status.scale_held_s == doctest::Approx(3.25));
    CHECK(status.slip_known);
    CHECK(status.slip_ratio == doctest::Approx(0.52));
    CHECK(status.slipping);
    CHECK(status.wheel_readings_rejected == 17);
    CHECK(status.scale_sources_disagree);
    CHECK(status.scale_disagreements == 2);

    kuupvo::status_t before_any{};
    daemon::set_scale_fields(std::nullopt, before_any);
    CHECK(int{before_any.scale_source} == int{kuupvo::status_t::SCALE_SOURCE_NONE});
    CHECK(before_any.scale_relative_sigma == 1e30f);
    CHECK(before_any.metres_per_vo_unit == 1.0);
    CHECK_FALSE(before_any.scale_is_metric);

    vo::Odometry odometry = tracked_frame();
    odometry.metric = metric;
    const kuupvo::slip_t slip = daemon::slip_message(odometry, Timestamp::from_ns(2'000'000'000), 2.0);
    CHECK(slip.frame_sequence == 4711);
    CHECK(slip.publish_time_us == 2'000'000);
    CHECK(slip.known);
    CHECK(slip.slipping);
    CHECK(slip.slip_ratio == doctest::Approx(0.52));
    CHECK(slip.wheel_distance_m == doctest::Approx(1.25));
    CHECK(slip.visual_distance_m == doctest::Approx(0.6));
    CHECK(slip.window_s == 2.0f);
    CHECK(slip.metres_per_vo_unit == 0.0408);
    CHECK(slip.scale_relative_sigma == doctest::Approx(0.0095));
}
