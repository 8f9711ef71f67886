#pragma once
// Where kuupvod's wheel odometry comes from (the wheel_odometry block): the dataset's wheel_odometry.txt in replay
// (capture/replay/wheel_odometry_file.hpp), or kuupvo.wheel_odometry_t on LCM. Before each frame the VO loop hands
// the pipeline's scale stage every reading up to that frame's time.
#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "common/config/schema.hpp"
#include "common/result.hpp"
#include "common/wheel_odometry.hpp"
#include "ipc/lcm_publisher/lcm_publisher.hpp"
#include "ipc/lcm_subscriber/wheel_odometry_subscriber.hpp"
#include "vo/pipeline.hpp"

namespace kuupvo::daemon {

enum class WheelOdometrySource { automatic, dataset, lcm, none };

inline constexpr std::array<config::Name<WheelOdometrySource>, 4> kWheelOdometrySourceNames{{
    {"auto", WheelOdometrySource::automatic},
    {"dataset", WheelOdometrySource::dataset},
    {"lcm", WheelOdometrySource::lcm},
    {"none", WheelOdometrySource::none},
}};

/// The "wheel_odometry" block; its meaning is in describe() below.
struct WheelOdometryConfig {
    WheelOdometrySource source = WheelOdometrySource::automatic;
    double max_ahead_s = 1.0;
};

template <class V>
void describe(V& v, WheelOdometryConfig& c) {
    v.choice("source", c.source, kWheelOdometrySourceNames,
             config::Doc("`auto`: in replay the dataset's `wheel_odometry.txt` when it has one (else none), live the "
                         "LCM channel; `dataset`: the file, an error when it is missing; `lcm`: the LCM channel "
                         "(needs `lcm.enabled`); `none`: the scale comes from the camera height alone"));
    v.field("max_ahead_s", c.max_ahead_s, config::Range<double>{0.001, 3600},
            config::Doc("an LCM reading stamped more than this after the frame being processed is left out and "
                        "counted (`wheel_readings_rejected` in VO_STATUS): a clock that is off, or a corrupt stamp, "
                        "would otherwise make every later reading look old")
                .unit("s"));
}

class WheelFeed {
public:
    /// The feed `config` asks for; nullptr for none. `replay_path` is empty live; `lcm` is nullptr when LCM is
    /// off. Fails when the source asked for cannot be had (no file, a file that does not parse, LCM off).
    static Result<std::unique_ptr<WheelFeed>> open(const WheelOdometryConfig& config, const std::string& replay_path,
                                                   ipc::LcmPublisher* lcm, const std::string& channel);
    virtual ~WheelFeed() = default;

    /// Appends to `readings` those up to `frame_time` not taken yet, oldest first, for the pipeline's scale stage.
    virtual void take_until(Timestamp frame_time, std::vector<WheelOdometrySample>& readings) = 0;
    /// For the log: where the readings come from.
    virtual std::string name() const = 0;
    /// Readings the feed itself left out (stamped too far ahead); the scale stage counts its own.
    virtual std::uint64_t rejected() const { return 0; }
};

/// Readings known in advance, as a replayed dataset has them.
class RecordedWheelFeed final : public WheelFeed {
public:
    RecordedWheelFeed(std::string name, std::vector<WheelOdometrySample> samples)
        : name_(std::move(name)), samples_(std::move(samples)) {}
    void take_until(Timestamp frame_time, std::vector<WheelOdometrySample>& readings) override;
    std::string name() const override { return name_; }

private:
    std::string name_;
    std::vector<WheelOdometrySample> samples_;
    std::size_t next_ = 0;
};

/// Readings as they arrive on LCM.
class LcmWheelFeed final : public WheelFeed {
public:
    LcmWheelFeed(lcm::LCM& lcm, const std::string& channel, double max_ahead_s)
        : channel_(channel), subscriber_(lcm, channel, max_ahead_s) {}
    void take_until(Timestamp frame_time, std::vector<WheelOdometrySample>& readings) override;
    std::string name() const override { return "LCM channel " + channel_; }
    std::uint64_t rejected() const override { return subscriber_.from_future(); }

private:
    std::string channel_;
    ipc::WheelOdometrySubscriber subscriber_;
};

}  // namespace kuupvo::daemon
