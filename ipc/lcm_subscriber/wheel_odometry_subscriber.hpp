#pragma once
// kuupvod's wheel-odometry input in live mode: kuupvo.wheel_odometry_t on lcm.channels.wheel_odometry, decoded into
// the cumulative-distance readings the scale estimator takes (common/wheel_odometry.hpp). The daemon's loop thread
// polls the LCM instance between frames and takes what arrived.
//
// It subscribes through LCM's C API, as VoSubscriber does (the C++ member callback trips UBSan).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include <kuupvo/wheel_odometry_t.hpp>

#include "common/log.hpp"
#include "common/wheel_odometry.hpp"

namespace kuupvo::ipc {

/// One message as a reading: its distance when valid, else the previous reading's distance advanced by the
/// speed over the time since (a controller that sends velocities only). nullopt for a message marked
/// QUALITY_INVALID, one with neither field valid, one whose utime is negative or beyond the year 2262, or a
/// velocity-only one not newer than the reading before; a velocity-only one without an earlier reading starts the
/// distance at 0.
std::optional<WheelOdometrySample> wheel_sample_from(const kuupvo::wheel_odometry_t& message,
                                                     const std::optional<WheelOdometrySample>& previous);

class WheelOdometrySubscriber {
public:
    /// Subscribes on `lcm` (which must outlive this object) to `channel`. A reading stamped more than `max_ahead_s`
    /// after poll()'s `now` is left out (counted in from_future(), logged at most every 10 s): taken, it would make
    /// every later reading look old.
    WheelOdometrySubscriber(lcm::LCM& lcm, const std::string& channel, double max_ahead_s);
    ~WheelOdometrySubscriber();
    WheelOdometrySubscriber(const WheelOdometrySubscriber&) = delete;
    WheelOdometrySubscriber& operator=(const WheelOdometrySubscriber&) = delete;

    /// Handles the messages LCM has waiting, without blocking; `now` on the readings' clock (the frames').
    void poll(Timestamp now);
    /// The readings received since the last call, oldest first.
    std::vector<WheelOdometrySample> take();

    std::uint64_t received() const { return received_; }
    /// Messages that gave no reading (invalid quality, no valid field) or did not decode.
    std::uint64_t unusable() const { return unusable_; }
    /// Messages stamped too far ahead of poll()'s `now`.
    std::uint64_t from_future() const { return from_future_; }

private:
    static void on_message(const lcm_recv_buf_t* buffer, const char* channel, void* self);

    lcm::LCM& lcm_;
    std::int64_t max_ahead_ns_;
    Timestamp now_;
    log::Throttle future_warnings_{10.0};
    lcm_subscription_t* subscription_ = nullptr;
    std::optional<WheelOdometrySample> last_;
    std::vector<WheelOdometrySample> pending_;
    std::uint64_t received_ = 0;
    std::uint64_t unusable_ = 0;
    std::uint64_t from_future_ = 0;
};

}  // namespace kuupvo::ipc
