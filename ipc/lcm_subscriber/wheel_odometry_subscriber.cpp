#include "ipc/lcm_subscriber/wheel_odometry_subscriber.hpp"

#include <cmath>
#include <cstdint>
#include <limits>

#include "common/log.hpp"

namespace kuupvo::ipc {

std::optional<WheelOdometrySample> wheel_sample_from(const kuupvo::wheel_odometry_t& message,
                                                     const std::optional<WheelOdometrySample>& previous) {
    if (message.quality == kuupvo::wheel_odometry_t::QUALITY_INVALID) return std::nullopt;
    // A time before the epoch, or past what nanoseconds in 64 bits hold (the year 2262), is no reading: its
    // conversion would overflow, and so would the difference of two such times.
    if (message.utime < 0 || message.utime > std::numeric_limits<std::int64_t>::max() / 1000) return std::nullopt;
    const Timestamp time = Timestamp::from_ns(message.utime * 1000);
    if (message.distance_valid && std::isfinite(message.distance_m))
        return WheelOdometrySample{time, message.distance_m};
    if (!message.velocity_valid || !std::isfinite(message.forward_velocity_mps)) return std::nullopt;
    if (!previous) return WheelOdometrySample{time, 0.0};
    const double dt = seconds_between(time, previous->time);
    if (dt <= 0) return std::nullopt;
    // Path length, so reversing counts as travel too.
    return WheelOdometrySample{time, previous->distance_m + std::abs(message.forward_velocity_mps) * dt};
}

WheelOdometrySubscriber::WheelOdometrySubscriber(lcm::LCM& lcm, const std::string& channel, double max_ahead_s)
    : lcm_(lcm), max_ahead_ns_(static_cast<std::int64_t>(max_ahead_s * 1e9)) {
    subscription_ = lcm_subscribe(lcm_.getUnderlyingLCM(), channel.c_str(), &WheelOdometrySubscriber::on_message, this);
}

WheelOdometrySubscriber::~WheelOdometrySubscriber() {
    if (subscription_) lcm_unsubscribe(lcm_.getUnderlyingLCM(), subscription_);
}

void WheelOdometrySubscriber::poll(Timestamp now) {
    now_ = now;
    while (lcm_.handleTimeout(0) > 0) {
    }
}

std::vector<WheelOdometrySample> WheelOdometrySubscriber::take() {
    std::vector<WheelOdometrySample> taken;
    taken.swap(pending_);
    return taken;
}

void WheelOdometrySubscriber::on_message(const lcm_recv_buf_t* buffer, const char*, void* self) {
    auto& subscriber = *static_cast<WheelOdometrySubscriber*>(self);
    ++subscriber.received_;
    kuupvo::wheel_odometry_t message{};
    if (message.decode(buffer->data, 0, static_cast<int>(buffer->data_size)) < 0) {
        ++subscriber.unusable_;
        return;
    }
    const auto sample = wheel_sample_from(message, subscriber.last_);
    if (!sample) {
        ++subscriber.unusable_;
        return;
    }
    if (sample->time.ns - subscriber.now_.ns > subscriber.max_ahead_ns_) {
        ++subscriber.from_future_;
        subscriber.future_warnings_.warn(
            subscriber.now_.seconds(), "wheels",
            log::str("wheel reading stamped ", sample->time.seconds(),
                     " s left out: ", seconds_between(sample->time, subscriber.now_),
                     " s after the frame (wheel_odometry.max_ahead_s); all are counted in VO_STATUS "
                     "wheel_readings_rejected"));
        return;
    }
    subscriber.last_ = sample;
    subscriber.pending_.push_back(*sample);
}

}  // namespace kuupvo::ipc
