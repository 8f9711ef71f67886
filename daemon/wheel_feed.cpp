#include "daemon/wheel_feed.hpp"

#include "capture/replay/wheel_odometry_file.hpp"
#include "common/log.hpp"
#include "ipc/lcm_subscriber/receive_check.hpp"

namespace kuupvo::daemon {

namespace {
constexpr const char* kLog = "kuupvod";
}

Result<std::unique_ptr<WheelFeed>> WheelFeed::open(const WheelOdometryConfig& config, const std::string& replay_path,
                                                   ipc::LcmPublisher* lcm, const std::string& channel) {
    WheelOdometrySource source = config.source;
    if (source == WheelOdometrySource::automatic) {
        if (replay_path.empty()) {
            source = WheelOdometrySource::lcm;
        } else {
            source =
                capture::find_wheel_odometry(replay_path) ? WheelOdometrySource::dataset : WheelOdometrySource::none;
        }
    }
    switch (source) {
        case WheelOdometrySource::none:
        case WheelOdometrySource::automatic: return std::unique_ptr<WheelFeed>();
        case WheelOdometrySource::dataset: {
            if (replay_path.empty())
                return make_error("wheel_odometry.source \"dataset\" needs a replay (--replay PATH)");
            const auto file = capture::find_wheel_odometry(replay_path);
            if (!file) {
                return make_error("wheel_odometry.source \"dataset\": " + replay_path + " has no " +
                                  capture::kWheelOdometryFileName);
            }
            auto samples = capture::read_wheel_odometry_file(*file);
            if (!samples) return make_error("wheel_odometry: " + samples.message());
            return std::unique_ptr<WheelFeed>(new RecordedWheelFeed(file->string(), std::move(*samples)));
        }
        case WheelOdometrySource::lcm: {
            if (lcm == nullptr) {
                return make_error(
                    "wheel_odometry.source is \"lcm\" (or \"auto\" live) but lcm.enabled is false: "
                    "turn LCM on or set wheel_odometry.source to \"none\"");
            }
            // A daemon that cannot hear the wheels still has poses to give: it runs on, scaled by the camera
            // height alone, rather than exit into a restart loop.
            if (auto receives = ipc::check_lcm_receives(lcm->connection(), lcm->url()); !receives) {
                log::error(kLog, "wheel odometry off: " + receives.message());
                return std::unique_ptr<WheelFeed>();
            }
            return std::unique_ptr<WheelFeed>(new LcmWheelFeed(lcm->connection(), channel, config.max_ahead_s));
        }
    }
    return std::unique_ptr<WheelFeed>();
}

void RecordedWheelFeed::take_until(Timestamp frame_time, std::vector<WheelOdometrySample>& readings) {
    while (next_ < samples_.size() && samples_[next_].time <= frame_time) readings.push_back(samples_[next_++]);
}

void LcmWheelFeed::take_until(Timestamp frame_time, std::vector<WheelOdometrySample>& readings) {
    // Live readings are handed on as they arrived: a reading just after the frame is extrapolated back to it.
    subscriber_.poll(frame_time);
    for (const WheelOdometrySample& sample : subscriber_.take()) readings.push_back(sample);
}

}  // namespace kuupvo::daemon
