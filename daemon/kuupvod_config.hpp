#pragma once
// The whole configuration of kuupvod: one block per module, each described beside its own struct. This is the
// one place where a config document is read (config/README.md documents every key).
#include <string>

#include <nlohmann/json.hpp>

#include "capture/live/capture_config.hpp"
#include "capture/replay/replay_config.hpp"
#include "common/camera_calibration.hpp"
#include "common/log.hpp"
#include "common/result.hpp"
#include "daemon/frame_budget.hpp"
#include "daemon/wheel_feed.hpp"
#include "ipc/frame_ring/frame_ring.hpp"
#include "ipc/lcm_publisher/lcm_publisher.hpp"
#include "vo/pipeline_config.hpp"

namespace kuupvo::daemon {

inline constexpr std::array<config::Name<log::Level>, 5> kLogLevelNames{{
    {"debug", log::Level::debug},
    {"info", log::Level::info},
    {"warn", log::Level::warn},
    {"error", log::Level::error},
    {"off", log::Level::off},
}};

struct LogConfig {
    log::Level level = log::Level::info;  ///< lowest level written to stderr
};

template <class V>
void describe(V& v, LogConfig& c) {
    v.choice("level", c.level, kLogLevelNames);
}

/// The shared-memory ring the capture thread writes every frame into (ipc/frame_ring). Its slots are sized from
/// the camera's image size.
struct FrameRingConfig {
    std::string name = "/kuupvo-frames";  ///< POSIX shm name: /dev/shm/kuupvo-frames
    int slots = 8;                        ///< frames the ring holds, [2, 64]
};

template <class V>
void describe(V& v, FrameRingConfig& c) {
    v.field("name", c.name);
    v.field("slots", c.slots, config::Range<int>{2, 64});
    const std::string problem = ipc::ring_name_problem(c.name);
    v.check(problem.empty(), "name", problem);
}

struct KuupvodConfig {
    LogConfig log;
    CameraCalibration camera;        ///< used when the source brings no calibration of its own
    capture::CaptureConfig capture;  ///< the live camera source
    capture::ReplayConfig replay;
    FrameRingConfig frame_ring;
    LoopConfig loop;                 ///< the VO loop's budget per frame and its load shedding
    vo::PipelineConfig vo;
    ipc::LcmConfig lcm;
    WheelOdometryConfig wheel_odometry;  ///< where the scale estimator's wheel readings come from (vo.scale)
};

template <class V>
void describe(V& v, KuupvodConfig& c) {
    v.section("log", c.log);
    v.section("camera", c.camera);
    v.section("capture", c.capture);
    v.section("replay", c.replay);
    v.section("frame_ring", c.frame_ring);
    v.section("loop", c.loop);
    v.section("vo", c.vo);
    v.section("lcm", c.lcm);
    v.section("wheel_odometry", c.wheel_odometry);
}

/// Reads a config document over the built-in defaults.
Result<KuupvodConfig> config_from_json(const nlohmann::json& document);
/// Reads a config file; an empty name gives the built-in defaults.
Result<KuupvodConfig> load_config(const std::string& file);
/// The effective config, every key included, as --print-config shows it.
nlohmann::ordered_json config_to_json(const KuupvodConfig& config);

}  // namespace kuupvo::daemon
