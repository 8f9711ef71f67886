#include "ipc/lcm_publisher/lcm_publisher.hpp"

#include <cstdlib>

namespace kuupvo::ipc {

std::string resolve_lcm_url(const std::string& configured) {
    if (!configured.empty()) return configured;
    const char* from_environment = std::getenv("LCM_DEFAULT_URL");
    if (from_environment != nullptr && from_environment[0] != '\0') return from_environment;
    return kDefaultLcmUrl;
}

bot_core::pose_t to_bot_core(const kuupvo::pose_t& pose) {
    bot_core::pose_t message{};
    message.utime = pose.capture_time_us;
    for (int i = 0; i < 3; ++i) message.pos[i] = pose.position[i];
    for (int i = 0; i < 4; ++i) message.orientation[i] = pose.orientation[i];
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

Status LcmPublisher::publish_pose(const kuupvo::pose_t& pose) {
    if (lcm_->publish(config_.channels.pose, &pose) != 0)
        return make_error("LCM: publishing on " + config_.channels.pose + " via " + url_ + " failed");
    if (config_.bot_core_pose) {
        const bot_core::pose_t compat = to_bot_core(pose);
        if (lcm_->publish(config_.channels.bot_core_pose, &compat) != 0)
            return make_error("LCM: publishing on " + config_.channels.bot_core_pose + " via " + url_ + " failed");
    }
    return {};
}

Status LcmPublisher::publish_slip(const kuupvo::slip_t& slip) {
    if (lcm_->publish(config_.channels.slip, &slip) != 0)
        return make_error("LCM: publishing on " + config_.channels.slip + " via " + url_ + " failed");
    return {};
}

Status LcmPublisher::publish_frame_inputs(const kuupvo::frame_inputs_t& inputs) {
    if (lcm_->publish(config_.channels.frame_inputs, &inputs) != 0)
        return make_error("LCM: publishing on " + config_.channels.frame_inputs + " via " + url_ + " failed");
    return {};
}

Status LcmPublisher::publish_config(const kuupvo::config_t& config) {
    if (lcm_->publish(config_.channels.config, &config) != 0)
        return make_error("LCM: publishing on " + config_.channels.config + " via " + url_ + " failed");
    return {};
}

Status LcmPublisher::publish_image(const std::string& channel, const bot_core::image_t& image) {
    if (lcm_->publish(channel, &image) != 0)
        return make_error("LCM: publishing on " + channel + " via " + url_ + " failed");
    return {};
}

Status LcmPublisher::publish_status(const kuupvo::status_t& status) {
    if (lcm_->publish(config_.channels.status, &status) != 0)
        return make_error("LCM: publishing on " + config_.channels.status + " via " + url_ + " failed");
    return {};
}

}  // namespace kuupvo::ipc
