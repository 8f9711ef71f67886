#pragma once
// The whole configuration of kuupvod: one block per module, each described beside its own struct. This is the
// one place where a config document is read. config/README.md's key tables are rendered from the describe()
// functions (`make config-reference`).
#include <string>

#include <nlohmann/json.hpp>

#include "capture/live/capture_config.hpp"
#include "capture/replay/replay_config.hpp"
#include "common/camera_calibration.hpp"
#include "common/log.hpp"
#include "common/result.hpp"
#include "daemon/frame_budget.hpp"
#include "daemon/preview_config.hpp"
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
    log::Level level = log::Level::info;
};

template <class V>
void describe(V& v, LogConfig& c) {
    v.choice("level", c.level, kLogLevelNames, config::Doc("lowest level written to stderr"));
}

/// The shared-memory ring the capture thread writes every frame into (ipc/frame_ring). Its slots are sized from
/// the camera's image size.
struct FrameRingConfig {
    std::string name = "/kuupvo-frames";
    int slots = 8;
    std::string mode = "0640";
    std::string group = "kuupvo";
};

template <class V>
void describe(V& v, FrameRingConfig& c) {
    v.field("name", c.name,
            config::Doc("POSIX shared-memory name, one leading slash and no other: the ring is "
                        "`/dev/shm/kuupvo-frames`. Give each concurrent kuupvod its own"));
    v.field("slots", c.slots, config::Range<int>{2, 64}, config::Doc("frames the ring holds"));
    v.field("mode", c.mode,
            config::Doc("permission bits of the ring, octal: the owner reads and writes, group and others may at most "
                        "read (within `0644`). Who may read it may watch the camera"));
    v.field("group", c.group,
            config::Doc("group of the ring, whose members may read the frames when `mode` lets the group read; "
                        "`\"\"`, or a group that does not exist, keeps kuupvod's own group. kuupvod's user must be a "
                        "member"));
    const std::string problem = ipc::ring_name_problem(c.name);
    v.check(problem.empty(), "name", problem);
    const auto mode = ipc::parse_ring_mode(c.mode);
    v.check(mode.has_value(), "mode", "must be three or four octal digits, as 0640");
    if (mode) {
        const std::string mode_problem = ipc::ring_mode_problem(*mode);
        v.check(mode_problem.empty(), "mode", mode_problem);
    }
}

/// Each block's paragraph, and each key's meaning, unit and range, are in the describe() functions.
struct KuupvodConfig {
    LogConfig log;
    CameraCalibration camera;
    capture::CaptureConfig capture;
    capture::ReplayConfig replay;
    FrameRingConfig frame_ring;
    LoopConfig loop;
    vo::PipelineConfig vo;
    ipc::LcmConfig lcm;
    WheelOdometryConfig wheel_odometry;
    PreviewConfig preview;
};

template <class V>
void describe(V& v, KuupvodConfig& c) {
    v.section("log", c.log, config::Doc("What kuupvod writes to stderr, which journald keeps under systemd."));
    v.section("camera", c.camera,
              config::Doc("The camera's calibration, used when the frame source brings none of its own (a live camera, "
                          "an image folder, a video). Dataset calibrations (KITTI calib.txt, EuRoC sensor.yaml, "
                          "kuupvo-synth camera.json) take precedence."));
    v.section("capture", c.capture,
              config::Doc("The camera kuupvod runs when it is started without `--replay` (as the systemd unit does). "
                          "The source does not need the camera at start: a device that is missing, refuses to open or "
                          "stops delivering is reopened with the backoff of `capture.retry`, while kuupvod keeps "
                          "running, tells systemd it is ready, keeps its watchdog fed and reports `camera lost` (with "
                          "the reason) in the sd_notify `STATUS=` line and in VO_STATUS (`STATE_CAMERA_LOST`). When "
                          "frames come back after a loss, tracking restarts with a firewall reset (the pose stays "
                          "continuous, `reset_counter` rises). The camera block must hold the calibration of the mode "
                          "asked for here: `capture.width` x `capture.height` must equal `camera.width` x "
                          "`camera.height`, and a device that settles on another size is refused (and retried) with a "
                          "message naming both. Which mode of the rover's IMX219-160 to ask for: [IMX219-160 modes on "
                          "a Jetson](#imx219-160-modes-on-a-jetson-v4l2-rg10), below the tables."));
    v.section("replay", c.replay, config::Doc("Replaying a recorded dataset (`kuupvod --replay PATH`)."));
    v.section("frame_ring", c.frame_ring,
              config::Doc("The shared-memory ring (`ipc/frame_ring`) into which the capture thread writes every frame; "
                          "the VO loop reads the newest frame from it, and other processes (a recorder, a preview) may "
                          "map it read-only. Each slot holds one image of the camera's size (grey, or BGR when "
                          "`replay.colour_to_grey` is false). kuupvod creates the ring exclusively with `mode` and "
                          "`group`. A ring of its own user of the same geometry, mode and group left by an earlier run "
                          "is taken over (its readers follow the new generation), and one of its own of another kind "
                          "is replaced. Any other object under the name (another user's, or one that is not a kuupvo "
                          "ring) stops kuupvod with an error naming its owner and mode, and is left in place. kuupvod "
                          "also refuses to start while another live process writes the ring (its pid runs with the "
                          "start time the ring records, and its heartbeat is recent). The ring is left in place at "
                          "exit, so that readers stay attached across restarts."));
    v.section("loop", c.loop,
              config::Doc("The VO loop's budget per frame and its load shedding (DESIGN.md: the budgeted loop). The "
                          "loop always takes the newest frame; the frames it had no time for are dropped and counted "
                          "(`frames_dropped` in VO_STATUS), and a frame whose work took longer than the budget counts "
                          "as an overrun. At `--pace fast` no frame is dropped (each is written once the last is "
                          "taken), but overruns are still counted. `loop.*` changes apply at SIGHUP without a "
                          "restart."));
    v.section("vo", c.vo,
              config::Doc("The VO pipeline. Pixel thresholds [px] apply at the image centre of the working image "
                          "(after undistortion and downscaling); the geometry works on unit bearing vectors, so the "
                          "same values serve the pinhole and the 160 degree fisheye."));
    v.section("lcm", c.lcm,
              config::Doc("Poses and health on LCM (`ipc/lcm/*.lcm`): `kuupvo.pose_t` for every processed frame, "
                          "`kuupvo.status_t` at `lcm.status_hz`, and optionally each pose again as libbot's "
                          "`bot_core.pose_t`. The URL is, in order: `--lcm-url`, `lcm.url`, `$LCM_DEFAULT_URL`, "
                          "`udpm://239.255.76.67:7667?ttl=0` (multicast that stays on this host). A URL LCM cannot "
                          "open stops kuupvod at start; a failed publication later is counted and warned about "
                          "(rate-limited), and the loop goes on. Only `lcm.status_hz` changes at SIGHUP; the rest "
                          "needs a restart."));
    v.section("wheel_odometry", c.wheel_odometry,
              config::Doc("Where the wheel readings for `vo.scale` come from. A replayed dataset's are in "
                          "`wheel_odometry.txt` in its folder (kuupvo-synth writes one): `# ` comment lines, then one "
                          "reading per line, `<timestamp [s]> <distance [m]>`, the timestamp on the clock of the "
                          "dataset's frames (its `times.txt`), strictly increasing, and the distance the rover "
                          "centre's cumulative path length from the encoders (the mean of the left and right wheels, "
                          "so an in-place turn adds nothing). Readings need not come one per frame: the estimator "
                          "interpolates. Live, the rover's controller publishes `kuupvo.wheel_odometry_t` "
                          "(`ipc/lcm/wheel_odometry_t.lcm`: distance and/or velocity, per-side speeds, a quality flag) "
                          "on `lcm.channels.wheel_odometry`, stamped with `CLOCK_MONOTONIC`."));
    v.section("preview", c.preview,
              config::Doc("The annotated preview on LCM, for the ground station (`kuupvo-dashboard`) and LCM image "
                          "viewers: the frame the VO processed, its features coloured by what became of them (PnP "
                          "inlier green, outlier red, mapped but not judged yellow, tracked without a map point blue, "
                          "new grey) with their flow as short lines, and a strip with the state, inliers / features, "
                          "the keyframe rule, resets, the scale, slip and the frame's time. Sent as a JPEG in libbot's "
                          "`bot_core.image_t` (`ipc/lcm/bot_core/image_t.lcm`). It is drawn and encoded by a thread of "
                          "its own at the lowest priority, never on the VO loop's budget: a preview due while the last "
                          "one is still in work is dropped and counted (`previews_dropped` in VO_STATUS and the "
                          "summary). Needs `lcm.enabled`; changes need a restart."));
}

/// Reads a config document over the built-in defaults.
Result<KuupvodConfig> config_from_json(const nlohmann::json& document);
/// Reads a config file; an empty name gives the built-in defaults.
Result<KuupvodConfig> load_config(const std::string& file);
/// The effective config, every key included, as --print-config shows it.
nlohmann::ordered_json config_to_json(const KuupvodConfig& config);

}  // namespace kuupvo::daemon
