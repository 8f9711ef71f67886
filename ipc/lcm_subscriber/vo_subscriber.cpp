#include "ipc/lcm_subscriber/vo_subscriber.hpp"

namespace kuupvo::ipc {

namespace {
/// Decodes one message and hands it on; false when it does not decode as `Message`.
template <class Message>
bool deliver(const lcm_recv_buf_t* buffer, const std::function<void(const Message&)>& handler) {
    Message message;
    if (message.decode(buffer->data, 0, static_cast<int>(buffer->data_size)) < 0) return false;
    if (handler) handler(message);
    return true;
}
}  // namespace

VoSubscriber::VoSubscriber(lcm::LCM& lcm, const LcmChannelsConfig& channels, VoHandlers handlers)
    : lcm_(lcm), handlers_(std::move(handlers)) {
    // LCM reads a channel name as a regular expression, as lcm-cpp's subscribe() does.
    pose_subscription_ = lcm_subscribe(lcm_.getUnderlyingLCM(), channels.pose.c_str(), &VoSubscriber::on_pose, this);
    status_subscription_ =
        lcm_subscribe(lcm_.getUnderlyingLCM(), channels.status.c_str(), &VoSubscriber::on_status, this);
}

VoSubscriber::~VoSubscriber() {
    if (pose_subscription_) lcm_unsubscribe(lcm_.getUnderlyingLCM(), pose_subscription_);
    if (status_subscription_) lcm_unsubscribe(lcm_.getUnderlyingLCM(), status_subscription_);
}

void VoSubscriber::on_pose(const lcm_recv_buf_t* buffer, const char*, void* self) {
    auto& subscriber = *static_cast<VoSubscriber*>(self);
    ++(deliver(buffer, subscriber.handlers_.pose) ? subscriber.poses_ : subscriber.undecodable_);
}

void VoSubscriber::on_status(const lcm_recv_buf_t* buffer, const char*, void* self) {
    auto& subscriber = *static_cast<VoSubscriber*>(self);
    ++(deliver(buffer, subscriber.handlers_.status) ? subscriber.statuses_ : subscriber.undecodable_);
}

}  // namespace kuupvo::ipc
