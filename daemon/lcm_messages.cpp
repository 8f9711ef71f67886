#include "daemon/lcm_messages.hpp"

#include <algorithm>

namespace kuupvo::daemon {

namespace {
std::int8_t pose_state(vo::TrackingState state) {
    switch (state) {
        case vo::TrackingState::initialising: return kuupvo::pose_t::STATE_INITIALISING;
        case vo::TrackingState::tracking: return kuupvo::pose_t::STATE_TRACKING;
        case vo::TrackingState::lost: return kuupvo::pose_t::STATE_LOST;
        case vo::TrackingState::orientation_only: return kuupvo::pose_t::STATE_ORIENTATION_ONLY;
    }
    return kuupvo::pose_t::STATE_LOST;
}

std::int8_t scale_source(vo::ScaleSource source) {
    switch (source) {
        case vo::ScaleSource::none: return kuupvo::status_t::SCALE_SOURCE_NONE;
        case vo::ScaleSource::camera_height: return kuupvo::status_t::SCALE_SOURCE_CAMERA_HEIGHT;
        case vo::ScaleSource::wheels: return kuupvo::status_t::SCALE_SOURCE_WHEELS;
        case vo::ScaleSource::fused: return kuupvo::status_t::SCALE_SOURCE_FUSED;
    }
    return kuupvo::status_t::SCALE_SOURCE_NONE;
}

/// LCM's float fields carry an unknown sigma as 1e30 (status_t, slip_t).
float finite_sigma(double relative_sigma) { return static_cast<float>(std::min(relative_sigma, 1e30)); }
}  // namespace

kuupvo::pose_t pose_message(const vo::Odometry& odometry, Timestamp publish_time) {
    const vo::OutputPose out = vo::output_pose(odometry);
    kuupvo::pose_t message{};
    message.capture_time_us = odometry.capture_time.microseconds();
    message.publish_time_us = publish_time.microseconds();
    message.frame_sequence = static_cast<std::int64_t>(odometry.sequence);
    for (int i = 0; i < 3; ++i) message.position[i] = out.T_w_c.translation()[i];
    const Eigen::Quaterniond& q = out.T_w_c.rotation();
    message.orientation[0] = q.w();
    message.orientation[1] = q.x();
    message.orientation[2] = q.y();
    message.orientation[3] = q.z();
    message.tracking_state = pose_state(out.state);
    message.scale_is_metric = out.scale_is_metric;
    message.reset_counter = static_cast<std::int32_t>(odometry.reset_counter);
    message.is_keyframe = odometry.keyframe;
    message.inlier_count = odometry.inliers;
    message.quality = static_cast<float>(odometry.quality);
    return message;
}

kuupvo::slip_t slip_message(const vo::Odometry& odometry, Timestamp publish_time, double window_s) {
    kuupvo::slip_t message{};
    message.capture_time_us = odometry.capture_time.microseconds();
    message.publish_time_us = publish_time.microseconds();
    message.frame_sequence = static_cast<std::int64_t>(odometry.sequence);
    message.window_s = static_cast<float>(window_s);
    if (!odometry.metric) return message;
    const vo::MetricOdometry& metric = *odometry.metric;
    message.known = metric.slip.known;
    message.slip_ratio = static_cast<float>(metric.slip.ratio);
    message.slipping = metric.slip.slipping;
    message.wheel_distance_m = static_cast<float>(metric.slip.wheel_distance_m);
    message.visual_distance_m = static_cast<float>(metric.slip.visual_distance_m);
    message.scale_is_metric = metric.scale_is_metric;
    message.metres_per_vo_unit = metric.metres_per_unit;
    message.scale_relative_sigma = finite_sigma(metric.relative_sigma);
    return message;
}

void set_scale_fields(const std::optional<vo::MetricOdometry>& scale, kuupvo::status_t& message) {
    const vo::MetricOdometry metric = scale.value_or(vo::MetricOdometry{});
    message.scale_is_metric = metric.scale_is_metric;
    message.metres_per_vo_unit = metric.metres_per_unit;
    message.scale_relative_sigma = finite_sigma(metric.relative_sigma);
    message.scale_source = scale_source(metric.source);
    message.scale_height_measurements = metric.height_measurements;
    message.scale_wheel_measurements = metric.wheel_measurements;
    message.scale_held_s = static_cast<float>(metric.held_s);
    message.slip_known = metric.slip.known;
    message.slip_ratio = static_cast<float>(metric.slip.ratio);
    message.slipping = metric.slip.slipping;
    message.wheel_readings_rejected = static_cast<std::int64_t>(metric.wheel_readings_rejected);
    message.scale_sources_disagree = metric.sources_disagree;
    message.scale_disagreements = static_cast<std::int32_t>(metric.scale_disagreements);
}

}  // namespace kuupvo::daemon
