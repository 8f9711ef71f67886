#include "ipc/lcm_publisher/lcm_publisher.hpp"

#include <cstdlib>

namespace kuupvo::ipc {

static_assert(static_cast<std::int8_t>(TrackingState::initialising) == kuupvo::pose_t::STATE_INITIALISING);
static_assert(static_cast<std::int8_t>(TrackingState::tracking) == kuupvo::pose_t::STATE_TRACKING);
static_assert(static_cast<std::int8_t>(TrackingState::lost) == kuupvo::pose_t::STATE_LOST);
static_assert(static_cast<std::int8_t>(DaemonState::starting) == kuupvo::status_t::STATE_STARTING);
static_assert(static_cast<std::int8_t>(DaemonState::initialising) == kuupvo::status_t::STATE_INITIALISING);
static_assert(static_cast<std::int8_t>(DaemonState::tracking) == kuupvo::status_t::STATE_TRACKING);
static_assert(static_cast<std::int8_t>(DaemonState::lost) == kuupvo::status_t::STATE_LOST);
static_assert(static_cast<std::int8_t>(DaemonState::camera_lost) == kuupvo::status_t::STATE_CAMERA_LOST);
static_assert(static_cast<std::int8_t>(DaemonState::stopping) == kuupvo::status_t::STATE_STOPPING);
static_assert(static_cast<std::int8_t>(ScaleSource::none) == kuupvo::status_t::SCALE_SOURCE_NONE);
static_assert(static_cast<std::int8_t>(ScaleSource::camera_height) == kuupvo::status_t::SCALE_SOURCE_CAMERA_HEIGHT);
static_assert(static_cast<std::int8_t>(ScaleSource::wheels) == kuupvo::status_t::SCALE_SOURCE_WHEELS);
static_assert(static_cast<std::int8_t>(ScaleSource::fused) == kuupvo::status_t::SCALE_SOURCE_FUSED);

std::string resolve_lcm_url(const std::string& configured) {
    if (!configured.empty()) return configured;
    const char* from_environment = std::getenv("LCM_DEFAULT_URL");
    if (from_environment != nullptr && from_environment[0] != '\0') return from_environment;
    return kDefaultLcmUrl;
}

namespace {
void copy_position_and_orientation(const Pose& T_w_c, double (&position)[3], double (&orientation)[4]) {
    for (int i = 0; i < 3; ++i) position[i] = T_w_c.translation()[i];
    const Eigen::Quaterniond& q = T_w_c.rotation();
    orientation[0] = q.w();
    orientation[1] = q.x();
    orientation[2] = q.y();
    orientation[3] = q.z();
}
}  // namespace

kuupvo::pose_t to_lcm(const PoseReport& report) {
    kuupvo::pose_t message{};
    message.capture_time_us = report.capture_time.microseconds();
    message.publish_time_us = report.publish_time.microseconds();
    message.frame_sequence = report.frame_sequence;
    copy_position_and_orientation(report.T_w_c, message.position, message.orientation);
    message.tracking_state = static_cast<std::int8_t>(report.tracking_state);
    message.scale_is_metric = report.scale_is_metric;
    message.reset_counter = report.reset_counter;
    message.is_keyframe = report.is_keyframe;
    message.inlier_count = report.inlier_count;
    message.quality = report.quality;
    return message;
}

bot_core::pose_t to_bot_core(const PoseReport& report) {
    bot_core::pose_t message{};
    message.utime = report.capture_time.microseconds();
    copy_position_and_orientation(report.T_w_c, message.pos, message.orientation);
    return message;
}

kuupvo::status_t to_lcm(const StatusReport& report) {
    kuupvo::status_t message{};
    message.publish_time_us = report.publish_time.microseconds();
    message.state = static_cast<std::int8_t>(report.state);
    message.frames_captured = report.frames_captured;
    message.frames_processed = report.frames_processed;
    message.frames_dropped = report.frames_dropped;
    message.overruns = report.overruns;
    message.loop_budget_ms = report.loop_budget_ms;
    message.preprocess_ms = report.stage_ms.preprocess;
    message.features_ms = report.stage_ms.features;
    message.matching_ms = report.stage_ms.matching;
    message.motion_ms = report.stage_ms.motion;
    message.total_ms = report.stage_ms.total;
    message.feature_count = report.feature_count;
    message.inlier_count = report.inlier_count;
    message.keyframes = report.keyframes;
    message.last_keyframe_rule = report.last_keyframe_rule;
    message.load_shedding_level = report.load_shedding_level;
    message.cpu_percent = report.cpu_percent;
    message.rss_bytes = report.rss_bytes;
    message.message = report.message;
    const ScaleStatus& scale = report.scale;
    message.scale_is_metric = scale.scale_is_metric;
    message.metres_per_vo_unit = scale.metres_per_vo_unit;
    message.scale_relative_sigma = scale.relative_sigma;
    message.scale_source = static_cast<std::int8_t>(scale.source);
    message.scale_height_measurements = scale.height_measurements;
    message.scale_wheel_measurements = scale.wheel_measurements;
    message.scale_held_s = scale.held_s;
    message.slip_known = scale.slip_known;
    message.slip_ratio = scale.slip_ratio;
    message.slipping = scale.slipping;
    message.latency_mean_ms = report.latency_mean_ms;
    message.latency_max_ms = report.latency_max_ms;
    return message;
}

Result<std::unique_ptr<LcmPublisher>> LcmPublisher::create(const LcmConfig& config) {
    std::string url = resolve_lcm_url(config.url);
    auto lcm = std::make_unique<lcm::LCM>(url);
    if (!lcm->good()) {
        return make_error("lcm.url: LCM cannot open '" + url + "'" +
                          (config.url.empty() ? std::string(" (from $LCM_DEFAULT_URL or the default)") : ""));
    }
    return std::unique_ptr<LcmPublisher>(new LcmPublisher(config, std::move(url), std::move(lcm)));
}

Status LcmPublisher::publish_pose(const PoseReport& report) {
    const kuupvo::pose_t message = to_lcm(report);
    if (lcm_->publish(config_.channels.pose, &message) != 0)
        return make_error("LCM: publishing on " + config_.channels.pose + " via " + url_ + " failed");
    if (config_.bot_core_pose) {
        const bot_core::pose_t compat = to_bot_core(report);
        if (lcm_->publish(config_.channels.bot_core_pose, &compat) != 0)
            return make_error("LCM: publishing on " + config_.channels.bot_core_pose + " via " + url_ + " failed");
    }
    return {};
}

kuupvo::slip_t to_lcm(const SlipReport& report) {
    kuupvo::slip_t message{};
    message.capture_time_us = report.capture_time.microseconds();
    message.publish_time_us = report.publish_time.microseconds();
    message.frame_sequence = report.frame_sequence;
    message.known = report.known;
    message.slip_ratio = report.slip_ratio;
    message.slipping = report.slipping;
    message.wheel_distance_m = report.wheel_distance_m;
    message.visual_distance_m = report.visual_distance_m;
    message.window_s = report.window_s;
    message.scale_is_metric = report.scale_is_metric;
    message.metres_per_vo_unit = report.metres_per_vo_unit;
    message.scale_relative_sigma = report.scale_relative_sigma;
    return message;
}

Status LcmPublisher::publish_slip(const SlipReport& report) {
    const kuupvo::slip_t message = to_lcm(report);
    if (lcm_->publish(config_.channels.slip, &message) != 0)
        return make_error("LCM: publishing on " + config_.channels.slip + " via " + url_ + " failed");
    return {};
}

Status LcmPublisher::publish_status(const StatusReport& report) {
    const kuupvo::status_t message = to_lcm(report);
    if (lcm_->publish(config_.channels.status, &message) != 0)
        return make_error("LCM: publishing on " + config_.channels.status + " via " + url_ + " failed");
    return {};
}

}  // namespace kuupvo::ipc
