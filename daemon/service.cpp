#include "daemon/service.hpp"

#include <chrono>
#include <csignal>
#include <optional>

#include <opencv2/core/utility.hpp>

#include "capture/live/reconnecting_source.hpp"
#include "common/log.hpp"
#include "common/progress_bar.hpp"
#include "daemon/capture_thread.hpp"
#include "daemon/config_reload.hpp"
#include "daemon/process_stats.hpp"
#include "daemon/signals.hpp"
#include "daemon/systemd_notify.hpp"
#include "daemon/vo_loop.hpp"
#include "ipc/frame_ring/frame_ring.hpp"
#include "ipc/lcm_publisher/lcm_publisher.hpp"

namespace kuupvo::daemon {

namespace {
constexpr const char* kLog = "kuupvod";
/// Longest the loop waits for a frame before it looks at signals, the status period and the watchdog again.
constexpr std::chrono::milliseconds kIdleWait{20};
/// A ring whose writer has shown no sign of life for this long is free to take over.
constexpr std::int64_t kRingWriterTimeoutNs = 1'000'000'000;

std::string joined(const std::vector<std::string>& items) {
    std::string out;
    for (const auto& item : items) out += (out.empty() ? "" : ", ") + item;
    return out;
}

/// Another live writer of the same ring (a second kuupvod) would interleave its frames with ours.
Status check_ring_unclaimed(const std::string& name, Timestamp now) {
    auto reader = ipc::FrameRingReader::open(name);
    if (reader && (*reader)->writer_alive(now.ns, kRingWriterTimeoutNs)) {
        return make_error("frame_ring.name: " + name + " is being written by another running process (another "
                          "kuupvod?): stop it, or give this one a frame_ring.name of its own");
    }
    return {};
}

/// A slot holds one image of the calibration's size: grey (a camera is always converted to grey), or BGR when a
/// replay keeps colour.
std::uint64_t slot_payload_bytes(const CameraCalibration& calibration, const KuupvodConfig& config, Pace pace) {
    const std::uint64_t channels = pace == Pace::live || config.replay.colour_to_grey ? 1 : 3;
    return static_cast<std::uint64_t>(calibration.width) * static_cast<std::uint64_t>(calibration.height) * channels;
}

/// loop.threads for OpenCV's parallel loops; OpenCV's own "default" is a negative count (its 0 means sequential
/// with some backends only).
void use_opencv_threads(int threads) {
    cv::setNumThreads(threads == 0 ? -1 : threads);
    log::info(kLog, log::str("OpenCV's parallel loops use ", cv::getNumThreads(), " thread(s) (loop.threads ", threads,
                             ")"));
}

void reload_config(const CommandLine& command_line, KuupvodConfig& running, VoLoop& loop) {
    const std::string& file = command_line.config_file;
    if (file.empty()) {
        log::warn(kLog, "SIGHUP: there is no --config file to reload (running on the built-in defaults)");
        return;
    }
    auto fresh = load_config(file);
    if (!fresh) {
        log::error(kLog, "SIGHUP: " + fresh.message() + "\nkeeping the running config");
        return;
    }
    apply_overrides(command_line, *fresh);
    const ConfigChanges changes = compare_configs(running, *fresh);
    if (changes.empty()) {
        log::info(kLog, "SIGHUP: " + file + " holds the running config: nothing to change");
        return;
    }
    if (auto applied = loop.apply(fresh->loop, fresh->lcm.status_hz); !applied) {
        log::error(kLog, "SIGHUP: " + applied.message() + "; keeping the running config");
        return;
    }
    log::info(kLog, "SIGHUP: reloaded " + file +
                        (changes.live.empty() ? "" : "; applied now: " + joined(changes.live)) +
                        (changes.need_restart.empty() ? ""
                                                      : "; these take effect only after a restart: " +
                                                            joined(changes.need_restart)));
    log::set_level(fresh->log.level);
    if (fresh->loop.threads != running.loop.threads) use_opencv_threads(fresh->loop.threads);
    running = with_live_part(running, *fresh);
}

}  // namespace

Status run_service(std::unique_ptr<capture::FrameSource> source, const CameraCalibration& calibration,
                   KuupvodConfig config, const CommandLine& command_line, vo::Pipeline& pipeline,
                   TrajectoryRecorder& trajectory, RunSummary& summary) {
    const VoLoop::Clock clock = [] { return capture::monotonic_now(); };
    SystemdNotifier notifier = SystemdNotifier::from_environment();
    const std::string source_name = source->name();
    const std::uint64_t total_frames = source->frame_count().value_or(0);

    auto budget = FrameBudget::create(config.loop, source->nominal_fps().value_or(0.0));
    if (!budget) return budget.error();

    std::unique_ptr<ipc::LcmPublisher> lcm;
    if (config.lcm.enabled) {
        auto opened = ipc::LcmPublisher::create(config.lcm);
        if (!opened) {
            return make_error(opened.message() +
                              (command_line.lcm_url.empty() ? std::string() : " (given with --lcm-url)"));
        }
        lcm = std::move(*opened);
        log::info(kLog, "publishing on LCM at " + lcm->url() + ": " + config.lcm.channels.pose + ", " +
                            config.lcm.channels.status +
                            (config.lcm.bot_core_pose ? ", " + config.lcm.channels.bot_core_pose : ""));
    } else {
        log::info(kLog, "LCM is off (lcm.enabled is false)");
    }

    if (auto unclaimed = check_ring_unclaimed(config.frame_ring.name, clock()); !unclaimed) return unclaimed;
    const ipc::FrameRingOptions ring_options{config.frame_ring.name,
                                             static_cast<std::uint32_t>(config.frame_ring.slots),
                                             slot_payload_bytes(calibration, config, command_line.pace)};
    auto writer = ipc::FrameRingWriter::create(ring_options, clock().ns);
    if (!writer) return writer.error();
    auto reader = ipc::FrameRingReader::open(ring_options.name);
    if (!reader) return reader.error();

    std::optional<vo::ScaleEstimator> scale;
    std::unique_ptr<WheelFeed> wheels;
    if (config.vo.scale.enabled) {
        auto feed = WheelFeed::open(config.wheel_odometry, command_line.replay_path, lcm.get(),
                                    config.lcm.channels.wheel_odometry);
        if (!feed) return feed.error();
        wheels = std::move(*feed);
        scale.emplace(config.vo.scale);
        log::info(kLog, "metric scale from the camera height (" + std::to_string(config.vo.scale.camera_height_m) +
                            " m)" + (wheels ? " and wheel odometry from " + wheels->name() : " alone: no wheel odometry"));
    }
    use_opencv_threads(config.loop.threads);
    // Where frames come at their own pace, a keyframe's bundle adjustment waits until its pose is out; at fast pace
    // nothing waits for a pose, and the keyframe's pose and points are then the adjusted ones.
    pipeline.defer_map_refinement(command_line.pace != Pace::fast);
    VoLoop loop(**reader, pipeline, std::move(*budget), config.lcm.status_hz,
                VoLoopSinks{lcm.get(), notifier, trajectory, summary}, clock,
                VoLoopScale{scale ? &*scale : nullptr, wheels.get()},
                command_line.pace == Pace::live ? LatencyOrigin::capture_time : LatencyOrigin::ring_write);
    static constexpr const char* kPaceNames[] = {"at fast pace", "at realtime pace", "live"};
    log::info(kLog, log::str(source_name, " ", kPaceNames[static_cast<int>(command_line.pace)],
                             " through the frame ring ", ring_options.name, "; budget ", loop.budget().budget_ms(),
                             " ms per frame"));

    FrameHandoff handoff;
    ProgressBar progress("frames", command_line.progress);
    // The run's CPU and wall time count from here: opening the source and building the pipeline are not the loop's.
    const Timestamp loop_started = clock();
    const double cpu_seconds_at_start = process_cpu_seconds();
    CaptureThread capture(std::move(source), **writer, handoff, command_line.pace, clock);
    while (true) {
        const SignalRequests signals = take_pending_signals();
        if (signals.statistics) log::info(kLog, loop.statistics(clock()));
        if (signals.reload) reload_config(command_line, config, loop);
        if (signals.stop) {
            log::info(kLog, std::string(signals.stop_signal == SIGINT ? "SIGINT" : "SIGTERM") + ": stopping");
            break;
        }
        // Read before the ring: when the capture thread had finished by now, every frame it wrote is in the ring.
        const CaptureState capture_state = handoff.state();
        loop.update_capture(capture_state);
        const bool processed = loop.process_newest();
        if (processed) handoff.taken(loop.frames_consumed());
        loop.tick(clock());
        progress.update(static_cast<std::uint64_t>(loop.budget().counters().captured), total_frames);
        if (!processed) {
            if (capture_state.finished) break;
            handoff.wait_written(loop.frames_consumed(), kIdleWait);
        }
    }

    loop.finish(clock());
    handoff.stop();
    capture.join();
    progress.finish();
    summary.set_source(capture.source().name(), capture.source().counters());
    summary.set_loop(loop.budget().counters(), loop.budget().budget_ms());
    if (scale) summary.set_scale(scale->last(), wheels ? wheels->name() : std::string());
    summary.set_process({seconds_between(clock(), loop_started), process_cpu_seconds() - cpu_seconds_at_start,
                         process_peak_rss_bytes()});
    return handoff.state().end;
}

}  // namespace kuupvo::daemon
