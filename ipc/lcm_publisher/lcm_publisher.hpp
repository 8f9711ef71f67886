#pragma once
// Publishes kuupvod's poses and health on LCM: kuupvo.pose_t on lcm.channels.pose (VO_POSE), kuupvo.status_t on
// lcm.channels.status (VO_STATUS) and, when lcm.bot_core_pose is on, the pose again as libbot's bot_core.pose_t on
// lcm.channels.bot_core_pose. The daemon makes the messages (daemon/lcm_messages.hpp); ipc/ knows nothing of vo/.
//
//   auto publisher = LcmPublisher::create(config.lcm);      // the URL: config, else $LCM_DEFAULT_URL, else default
//   publisher->publish_pose(message);
//
// Only the LCM 1.3.1 API is used (the rover has 1.3.1).
#include <array>
#include <cstdint>
#include <memory>
#include <string>

#include <lcm/lcm-cpp.hpp>

#include <bot_core/pose_t.hpp>
#include <kuupvo/config_t.hpp>
#include <kuupvo/frame_inputs_t.hpp>
#include <kuupvo/pose_t.hpp>
#include <kuupvo/slip_t.hpp>
#include <kuupvo/status_t.hpp>
#include "ipc/lcm_publisher/bot_core_image.hpp"

#include "common/config/schema.hpp"
#include "common/result.hpp"

namespace kuupvo::ipc {

/// LCM's own default: multicast that stays on this host (ttl=0).
inline constexpr const char* kDefaultLcmUrl = "udpm://239.255.76.67:7667?ttl=0";
/// LCM limits channel names to 63 bytes.
inline constexpr std::size_t kMaxLcmChannelLength = 63;

/// The channels of the "lcm" block; each key's meaning is in describe() below.
struct LcmChannelsConfig {
    std::string pose = "VO_POSE";
    std::string status = "VO_STATUS";
    std::string bot_core_pose = "POSE";
    std::string slip = "VO_SLIP";
    std::string wheel_odometry = "WHEEL_ODOMETRY";
    std::string frame_inputs = "VO_FRAME_INPUTS";
    std::string config = "VO_CONFIG";
};

/// The "lcm" block; each key's meaning, unit and range are in describe() below.
struct LcmConfig {
    bool enabled = true;
    std::string url;  // empty: $LCM_DEFAULT_URL, else kDefaultLcmUrl
    LcmChannelsConfig channels;
    bool bot_core_pose = false;
    double status_hz = 1.0;
};

namespace detail {
inline bool valid_channel(const std::string& name) { return !name.empty() && name.size() <= kMaxLcmChannelLength; }
inline const std::string kChannelRule = "must be 1 to 63 characters";
}  // namespace detail

template <class V>
void describe(V& v, LcmChannelsConfig& c) {
    v.field("pose", c.pose, config::Doc("channel of `kuupvo.pose_t`, one per processed frame"));
    v.field("status", c.status, config::Doc("channel of `kuupvo.status_t`, at `lcm.status_hz`"));
    v.field("bot_core_pose", c.bot_core_pose,
            config::Doc("channel of the `bot_core.pose_t` copy, when `lcm.bot_core_pose` is on"));
    v.check(detail::valid_channel(c.pose), "pose", detail::kChannelRule);
    v.check(detail::valid_channel(c.status), "status", detail::kChannelRule);
    v.check(detail::valid_channel(c.bot_core_pose), "bot_core_pose", detail::kChannelRule);
    v.field("slip", c.slip,
            config::Doc("channel of `kuupvo.slip_t`, one per processed frame while wheel odometry comes in "
                        "(`vo.scale.slip`)"));
    v.field("wheel_odometry", c.wheel_odometry,
            config::Doc("channel kuupvod reads `kuupvo.wheel_odometry_t` from when `wheel_odometry.source` is `lcm` "
                        "(or `auto` live)"));
    v.check(detail::valid_channel(c.slip), "slip", detail::kChannelRule);
    v.check(detail::valid_channel(c.wheel_odometry), "wheel_odometry", detail::kChannelRule);
    v.field("frame_inputs", c.frame_inputs,
            config::Doc("channel of `kuupvo.frame_inputs_t`, one per processed frame: its load level and wheel "
                        "readings, for an exact replay of a recording (`--as-recorded`)"));
    v.field("config", c.config,
            config::Doc("channel of `kuupvo.config_t`: the effective config and calibration, at start, after a "
                        "reload and every 5 s"));
    v.check(detail::valid_channel(c.frame_inputs), "frame_inputs", detail::kChannelRule);
    v.check(detail::valid_channel(c.config), "config", detail::kChannelRule);
    const std::string* names[] = {&c.pose,           &c.status,       &c.bot_core_pose, &c.slip,
                                  &c.wheel_odometry, &c.frame_inputs, &c.config};
    bool distinct = true;
    for (std::size_t i = 0; i < std::size(names); ++i)
        for (std::size_t j = i + 1; j < std::size(names); ++j) distinct = distinct && *names[i] != *names[j];
    v.check(distinct, "pose", "the lcm.channels must differ from each other");
}

template <class V>
void describe(V& v, LcmConfig& c) {
    v.field("enabled", c.enabled, config::Doc("publish at all; `false` makes no LCM instance (offline replays)"));
    v.field("url", c.url,
            config::Doc("LCM provider URL, e.g. `udpm://239.255.76.67:7667?ttl=0`, `memq://`, "
                        "`file:///tmp/vo.lcmlog?mode=w`; empty: `$LCM_DEFAULT_URL`, else the default above"));
    v.section("channels", c.channels);
    v.field("bot_core_pose", c.bot_core_pose,
            config::Doc("also publish each pose as libbot's `bot_core.pose_t` (utime = capture time; velocities and "
                        "accelerations zero)"));
    v.field("status_hz", c.status_hz, config::Range<double>{0.1, 10.0},
            config::Doc("status messages per second (the design asks for 1-2 Hz); also the rate of the sd_notify "
                        "`STATUS=` lines")
                .unit("Hz"));
}

/// The URL to open: the configured one, else $LCM_DEFAULT_URL, else kDefaultLcmUrl.
std::string resolve_lcm_url(const std::string& configured);

/// bot_core.pose_t has no field for the VO's state; velocity, rotation rate and acceleration are not estimated and
/// stay zero. utime is the capture time.
bot_core::pose_t to_bot_core(const kuupvo::pose_t& pose);

class LcmPublisher {
public:
    /// Opens the LCM provider; an error names the URL (and lcm.url) when LCM cannot open it.
    static Result<std::unique_ptr<LcmPublisher>> create(const LcmConfig& config);

    /// Publishes the pose, and its bot_core.pose_t copy when configured.
    Status publish_pose(const kuupvo::pose_t& pose);
    Status publish_status(const kuupvo::status_t& status);
    Status publish_slip(const kuupvo::slip_t& slip);
    Status publish_frame_inputs(const kuupvo::frame_inputs_t& inputs);
    Status publish_config(const kuupvo::config_t& config);
    /// An image (the annotated preview) on `channel`. LCM's publish is thread-safe: the preview's own thread calls
    /// it while the VO thread publishes poses.
    Status publish_image(const std::string& channel, const bot_core::image_t& image);

    const std::string& url() const { return url_; }
    /// The LCM instance, for a subscriber in the same process (with memq:// it is the only way to receive).
    lcm::LCM& connection() { return *lcm_; }

private:
    LcmPublisher(LcmConfig config, std::string url, std::unique_ptr<lcm::LCM> lcm)
        : config_(std::move(config)), url_(std::move(url)), lcm_(std::move(lcm)) {}

    LcmConfig config_;
    std::string url_;
    std::unique_ptr<lcm::LCM> lcm_;
};

}  // namespace kuupvo::ipc
