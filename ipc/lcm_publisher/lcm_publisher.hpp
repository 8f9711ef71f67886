#pragma once
// Publishes kuupvod's poses and health on LCM: kuupvo.pose_t on lcm.channels.pose (VO_POSE), kuupvo.status_t on
// lcm.channels.status (VO_STATUS) and, when lcm.bot_core_pose is on, the pose again as libbot's bot_core.pose_t on
// lcm.channels.bot_core_pose. The inputs are plain structs (ipc/ knows nothing of vo/); the daemon fills them.
//
//   auto publisher = LcmPublisher::create(config.lcm);      // the URL: config, else $LCM_DEFAULT_URL, else default
//   publisher->publish_pose(report);
//
// Only the LCM 1.3.1 API is used (the rover has 1.3.1).
#include <array>
#include <cstdint>
#include <memory>
#include <string>

#include <lcm/lcm-cpp.hpp>

#include <bot_core/pose_t.hpp>
#include <kuupvo/pose_t.hpp>
#include <kuupvo/slip_t.hpp>
#include <kuupvo/status_t.hpp>

#include "common/config/schema.hpp"
#include "common/pose.hpp"
#include "common/result.hpp"
#include "common/timestamp.hpp"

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
    const std::string* names[] = {&c.pose, &c.status, &c.bot_core_pose, &c.slip, &c.wheel_odometry};
    bool distinct = true;
    for (std::size_t i = 0; i < std::size(names); ++i)
        for (std::size_t j = i + 1; j < std::size(names); ++j) distinct = distinct && *names[i] != *names[j];
    v.check(distinct, "pose", "the pose, status, bot_core_pose, slip and wheel_odometry channels must differ");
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

/// Values match kuupvo.pose_t's STATE_ constants.
enum class TrackingState : std::int8_t { initialising = 0, tracking = 1, lost = 2 };

struct PoseReport {
    Timestamp capture_time;              ///< the frame's exposure time
    Timestamp publish_time;              ///< CLOCK_MONOTONIC at publication
    std::int64_t frame_sequence = 0;     ///< the frame's sequence number at its source
    Pose T_w_c;                          ///< camera-to-world, world = first camera frame [m or VO units]
    TrackingState tracking_state = TrackingState::initialising;
    bool scale_is_metric = false;
    int reset_counter = 0;
    bool is_keyframe = false;
    int inlier_count = 0;
    float quality = 0;                   ///< 0 .. 1
};

/// Values match kuupvo.status_t's STATE_ constants.
enum class DaemonState : std::int8_t {
    starting = 0, initialising = 1, tracking = 2, lost = 3, camera_lost = 4, stopping = 5
};

/// Mean time per processed frame of each pipeline stage over the last status period [ms].
struct StageTimesMs {
    float preprocess = 0;
    float features = 0;
    float matching = 0;
    float motion = 0;
    float total = 0;
};

/// Values match kuupvo.status_t's SCALE_SOURCE_ constants.
enum class ScaleSource : std::int8_t { none = 0, camera_height = 1, wheels = 2, fused = 3 };

/// The metric scale and wheel slip of the last processed frame, as VO_STATUS carries them.
struct ScaleStatus {
    bool scale_is_metric = false;
    double metres_per_vo_unit = 1;       ///< [m per VO unit]
    float relative_sigma = 1e30f;        ///< 1-sigma, relative; 1e30 while unknown
    ScaleSource source = ScaleSource::none;
    int height_measurements = 0;
    int wheel_measurements = 0;
    float held_s = 0;                    ///< capture time since the last measuring keyframe [s]
    bool slip_known = false;
    float slip_ratio = 0;                ///< 0 .. 1
    bool slipping = false;
};

struct StatusReport {
    Timestamp publish_time;              ///< CLOCK_MONOTONIC at publication
    DaemonState state = DaemonState::starting;
    std::int64_t frames_captured = 0;
    std::int64_t frames_processed = 0;
    std::int64_t frames_dropped = 0;
    std::int64_t overruns = 0;
    float loop_budget_ms = 0;
    StageTimesMs stage_ms;
    int feature_count = 0;
    int inlier_count = 0;
    std::int64_t keyframes = 0;
    std::string last_keyframe_rule;
    int load_shedding_level = 0;
    float cpu_percent = 0;               ///< % of one core
    std::int64_t rss_bytes = 0;
    std::string message;
    ScaleStatus scale;                   ///< the defaults while vo.scale is off
    float latency_mean_ms = 0;           ///< frame to pose publication over the period (status_t)
    float latency_max_ms = 0;
};

/// Wheel slip for one processed frame (kuupvo.slip_t's fields).
struct SlipReport {
    Timestamp capture_time;
    Timestamp publish_time;
    std::int64_t frame_sequence = 0;
    bool known = false;
    float slip_ratio = 0;            ///< 0 .. 1
    bool slipping = false;
    float wheel_distance_m = 0;
    float visual_distance_m = 0;
    float window_s = 0;
    bool scale_is_metric = false;
    double metres_per_vo_unit = 1;
    float scale_relative_sigma = 0;
};

kuupvo::pose_t to_lcm(const PoseReport& report);
kuupvo::slip_t to_lcm(const SlipReport& report);
/// bot_core.pose_t has no field for the VO's state; velocity, rotation rate and acceleration are not estimated and
/// stay zero. utime is the capture time.
bot_core::pose_t to_bot_core(const PoseReport& report);
kuupvo::status_t to_lcm(const StatusReport& report);

class LcmPublisher {
public:
    /// Opens the LCM provider; an error names the URL (and lcm.url) when LCM cannot open it.
    static Result<std::unique_ptr<LcmPublisher>> create(const LcmConfig& config);

    /// Publishes the pose, and its bot_core.pose_t copy when configured.
    Status publish_pose(const PoseReport& report);
    Status publish_status(const StatusReport& report);
    Status publish_slip(const SlipReport& report);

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
