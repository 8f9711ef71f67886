#pragma once
// One LCM channel decoded as one message type and handed to a callback, through LCM's C API (the C++ wrapper's
// member-function callback trips UBSan; see vo_subscriber.hpp). For tools and tests that watch other channels
// than the pose and the status (VO_SLIP, VO_PREVIEW).
//
//   ipc::MessageSubscription<kuupvo::slip_t> slip(lcm, "VO_SLIP", [](const kuupvo::slip_t& s) { ... });
#include <cstdint>
#include <functional>
#include <string>

#include <lcm/lcm-cpp.hpp>

namespace kuupvo::ipc {

template <class Message>
class MessageSubscription {
public:
    /// Subscribes on `lcm` (which must outlive this object); LCM reads `channel` as a regular expression.
    MessageSubscription(lcm::LCM& lcm, const std::string& channel, std::function<void(const Message&)> handler)
        : lcm_(lcm), handler_(std::move(handler)) {
        subscription_ = lcm_subscribe(lcm_.getUnderlyingLCM(), channel.c_str(), &MessageSubscription::on_message, this);
    }
    ~MessageSubscription() {
        if (subscription_) lcm_unsubscribe(lcm_.getUnderlyingLCM(), subscription_);
    }
    MessageSubscription(const MessageSubscription&) = delete;
    MessageSubscription& operator=(const MessageSubscription&) = delete;

    std::uint64_t received() const { return received_; }
    /// Messages on the channel that did not decode as `Message` (another sender, another type version).
    std::uint64_t undecodable() const { return undecodable_; }

private:
    static void on_message(const lcm_recv_buf_t* buffer, const char*, void* self) {
        auto& subscription = *static_cast<MessageSubscription*>(self);
        Message message;
        if (message.decode(buffer->data, 0, static_cast<int>(buffer->data_size)) < 0) {
            ++subscription.undecodable_;
            return;
        }
        ++subscription.received_;
        if (subscription.handler_) subscription.handler_(message);
    }

    lcm::LCM& lcm_;
    std::function<void(const Message&)> handler_;
    lcm_subscription_t* subscription_ = nullptr;
    std::uint64_t received_ = 0;
    std::uint64_t undecodable_ = 0;
};

}  // namespace kuupvo::ipc
