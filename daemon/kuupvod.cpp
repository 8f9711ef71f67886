#include "daemon/kuupvod.hpp"

#include <chrono>
#include <csignal>

#include <opencv2/core/utility.hpp>

#include "capture/live/open_live_source.hpp"
#include "capture/replay/open_replay.hpp"
#include "common/config/json_visitors.hpp"
#include "common/log.hpp"
#include "common/progress_bar.hpp"
#include "daemon/annotation_sinks.hpp"
#include "daemon/capture_thread.hpp"
#include "daemon/config_reload.hpp"
#include "daemon/loop_reporter.hpp"
#include "daemon/process_stats.hpp"
#include "daemon/signals.hpp"
#include "daemon/systemd_notify.hpp"
#include "daemon/vo_loop.hpp"

namespace kuupvo::daemon {

namespace {
constexpr const char* kLog = "kuupvod";
/// Longest the loop waits for a frame before it looks at signals, the status period and the watchdog again.
constexpr std::chrono::milliseconds kIdleWait{20};
/// How often the effective config goes out again, for a recorder started after the daemon.
constexpr double kConfigRepeatS = 5.0;
/// A ring whose writer has shown no sign of life for this long is free to take over.
constexpr std::int64_t kRingWriterTimeoutNs = 1'000'000'000;
/// How often --summary-json is written while the daemon runs, so that an abnormal end leaves a recent one.
constexpr std::int64_t kSummaryPeriodNs = 5'000'000'000;

std::string joined(const std::vector<std::string>& items) {
    std::string out;
    for (const auto& item : items) out += (out.empty() ? "" : ", ") + item;
    return out;
}

/// The camera of the capture block. It is not opened here: the source opens it in the capture thread and retries
/// while it is missing, so a camera that is absent at start is reported like a lost one.
Result<std::unique_ptr<capture::FrameSource>> open_camera(const KuupvodConfig& config) {
    const capture::CaptureConfig& capture = config.capture;
    if (capture.kind == capture::CaptureKind::replay) {
        return make_error(
            "capture.kind is replay: give --replay PATH to replay a dataset, or set capture.kind to "
            "v4l2 or libcamera to run a camera");
    }
    // The calibration belongs to one camera mode (config/README.md: IMX219-160 modes).
    if (capture.width != config.camera.width || capture.height != config.camera.height) {
        return make_error(log::str("capture.width x capture.height (", capture.width, "x", capture.height,
                                   ") differs from camera.width x camera.height (", config.camera.width, "x",
                                   config.camera.height, "): the calibration must be of the mode the camera runs"));
    }
    return capture::open_live_source(capture);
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
    log::info(kLog,
              log::str("OpenCV's parallel loops use ", cv::getNumThreads(), " thread(s) (loop.threads ", threads, ")"));
}

void reload_config(const CommandLine& command_line, KuupvodConfig& running, VoLoop& loop, LoopReporter& reporter) {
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
    if (auto applied = loop.apply(fresh->loop); !applied) {
        log::error(kLog, "SIGHUP: " + applied.message() + "; keeping the running config");
        return;
    }
    reporter.set_status_hz(fresh->lcm.status_hz);
    log::info(kLog, "SIGHUP: reloaded " + file +
                        (changes.live.empty() ? "" : "; applied now: " + joined(changes.live)) +
                        (changes.need_restart.empty()
                             ? ""
                             : "; these take effect only after a restart: " + joined(changes.need_restart)));
    log::set_level(fresh->log.level);
    if (fresh->loop.threads != running.loop.threads) use_opencv_threads(fresh->loop.threads);
    running = with_live_part(running, *fresh);
}
}  // namespace

Result<std::unique_ptr<Kuupvod>> Kuupvod::create(KuupvodConfig config, const CommandLine& command_line, Clock& clock) {
    std::unique_ptr<Kuupvod> daemon(new Kuupvod(std::move(config), command_line, clock));
    if (auto opened = daemon->open_source(); !opened) return opened.error();
    if (auto opened = daemon->open_outputs(); !opened) return opened.error();
    return daemon;
}

Status Kuupvod::open_as_recorded() {
    const std::string& recording = command_line_.replay_path;
    const std::string config_file = recording + "/" + kRecordingConfig;
    auto recorded = load_config(config_file);
    if (!recorded) return make_error("--as-recorded: " + recorded.message());
    // What shapes the poses comes from the recording; where this run publishes and its ring stay this run's.
    config_.vo = recorded->vo;
    config_.camera = recorded->camera;
    config_.loop.threads = recorded->loop.threads;
    auto inputs = RecordedFrameInputs::read(recording + "/" + kRecordingLcmLog, recorded->lcm.channels.frame_inputs);
    if (!inputs) return make_error("--as-recorded: " + inputs.message());
    recorded_inputs_ = inputs->frames();
    auto source = capture::open_replay(recording, config_.replay);
    if (!source) return source.error();
    source_ = std::make_unique<AsRecordedSource>(std::move(*source), recorded_inputs_);
    log::info(kLog, log::str("as recorded: ", recorded_inputs_.size(),
                             " frames processed live, with the vo and "
                             "camera blocks of ",
                             config_file));
    return {};
}

Status Kuupvod::open_source() {
    if (command_line_.as_recorded) {
        if (auto opened = open_as_recorded(); !opened) return opened;
    } else {
        auto source = command_line_.replay_path.empty()
                          ? open_camera(config_)
                          : capture::open_replay(command_line_.replay_path, config_.replay);
        if (!source) return source.error();
        source_ = std::move(*source);
    }
    calibration_ = config_.camera;
    if (auto own = source_->calibration()) {
        calibration_ = *own;
        log::info(kLog, "using the calibration that comes with " + source_->name());
    } else if (!config_.camera.calibrated) {
        log::warn(kLog,
                  "the camera block holds placeholder intrinsics (camera.calibrated is false): poses will be "
                  "wrong until the camera is calibrated");
    }
    auto pipeline = vo::Pipeline::create(calibration_, config_.vo, clock_);
    if (!pipeline) return pipeline.error();
    pipeline_ = std::move(*pipeline);
    // Where frames come at their own pace, a keyframe's bundle adjustment waits until its pose is out; at fast pace
    // nothing waits for a pose, and the keyframe's pose and points are then the adjusted ones.
    pipeline_->defer_map_refinement(command_line_.pace != Pace::fast || command_line_.as_recorded);
    return {};
}

Status Kuupvod::open_outputs() {
    auto budget = FrameBudget::create(config_.loop, source_->nominal_fps().value_or(0.0));
    if (!budget) return budget.error();
    budget_.emplace(std::move(*budget));

    if (config_.lcm.enabled) {
        auto opened = ipc::LcmPublisher::create(config_.lcm);
        if (!opened) {
            return make_error(opened.message() +
                              (command_line_.lcm_url.empty() ? std::string() : " (given with --lcm-url)"));
        }
        lcm_ = std::move(*opened);
        log::info(kLog, "publishing on LCM at " + lcm_->url() + ": " + config_.lcm.channels.pose + ", " +
                            config_.lcm.channels.status +
                            (config_.lcm.bot_core_pose ? ", " + config_.lcm.channels.bot_core_pose : ""));
    } else {
        log::info(kLog, "LCM is off (lcm.enabled is false)");
    }

    // LCM first: a daemon that cannot publish fails before it touches the ring.
    const ipc::FrameRingOptions ring_options{config_.frame_ring.name,
                                             static_cast<std::uint32_t>(config_.frame_ring.slots),
                                             slot_payload_bytes(calibration_, config_, command_line_.pace),
                                             ipc::parse_ring_mode(config_.frame_ring.mode).value(),
                                             config_.frame_ring.group,
                                             kRingWriterTimeoutNs};
    auto writer = ipc::FrameRingWriter::create(ring_options, clock_.now().ns);
    if (!writer) return writer.error();
    ring_writer_ = std::move(*writer);
    auto reader = ipc::FrameRingReader::open(ring_options.name);
    if (!reader) return reader.error();
    ring_reader_ = std::move(*reader);

    if (config_.preview.enabled && lcm_) {
        preview_ = std::make_unique<AnnotationWorker>("preview", config_.preview.width, 1.0 / config_.preview.rate_hz,
                                                      AnnotationWorker::WhenBusy::drop,
                                                      lcm_preview_sink(*lcm_, config_.preview));
        log::info(kLog, log::str("annotated preview on ", config_.preview.channel, " at most ", config_.preview.rate_hz,
                                 " Hz, ", config_.preview.width, " px wide"));
    }
    if (!command_line_.annotated_video.empty()) {
        auto sink = annotated_replay_sink(command_line_.annotated_video, source_->nominal_fps().value_or(10.0));
        if (!sink) return sink.error();
        annotated_replay_ = std::make_unique<AnnotationWorker>("annotated replay", config_.preview.width, 0.0,
                                                               AnnotationWorker::WhenBusy::wait, std::move(*sink));
    }

    if (config_.vo.scale.enabled && command_line_.as_recorded) {
        log::info(kLog, "metric scale with the wheel readings the live daemon had, frame by frame");
    } else if (config_.vo.scale.enabled) {
        auto feed = WheelFeed::open(config_.wheel_odometry, command_line_.replay_path, lcm_.get(),
                                    config_.lcm.channels.wheel_odometry);
        if (!feed) return feed.error();
        wheels_ = std::move(*feed);
        log::info(kLog, "metric scale from the camera height (" + std::to_string(config_.vo.scale.camera_height_m) +
                            " m)" +
                            (wheels_ ? " and wheel odometry from " + wheels_->name() : " alone: no wheel odometry"));
    }
    return {};
}

void Kuupvod::publish_config() {
    if (!lcm_) return;
    kuupvo::config_t message;
    message.publish_time_us = clock_.now().microseconds();
    message.ring_generation = static_cast<std::int64_t>(ring_writer_->generation());
    message.config_json = config_to_json(config_).dump(2);
    nlohmann::ordered_json camera;
    camera["camera"] = config::write(calibration_);
    message.camera_json = camera.dump(2);
    if (auto sent = lcm_->publish_config(message); !sent) log::warn(kLog, sent.message());
}

RunResults Kuupvod::run() {
    RunResults results;
    SystemdNotifier notifier = SystemdNotifier::from_environment();
    const std::string source_name = source_->name();
    const std::uint64_t total_frames = source_->frame_count().value_or(0);
    use_opencv_threads(config_.loop.threads);

    LoopReporter reporter(notifier, lcm_.get(), results.summary, *budget_, config_.lcm.status_hz, clock_.now());
    reporter.watch_preview(preview_.get());
    VoLoop loop(
        *ring_reader_, *pipeline_, *budget_,
        VoLoopSinks{lcm_.get(), results.trajectory, results.summary, reporter, preview_.get(), annotated_replay_.get()},
        clock_,
        VoLoopOptions{wheels_.get(), config_.vo.scale.slip.window_s,
                      command_line_.pace == Pace::live ? LatencyOrigin::capture_time : LatencyOrigin::ring_write,
                      command_line_.as_recorded ? &recorded_inputs_ : nullptr});
    static constexpr const char* kPaceNames[] = {"at fast pace", "at realtime pace", "live"};
    log::info(kLog,
              log::str(source_name, " ", kPaceNames[static_cast<int>(command_line_.pace)], " through the frame ring ",
                       config_.frame_ring.name, "; budget ", budget_->budget_ms(), " ms per frame"));

    // Outputs of an earlier run are replaced before the first frame, never left to be taken for this one's.
    if (const std::string& file = command_line_.trajectory_file; !file.empty()) {
        if (auto streaming = results.trajectory.stream_to(file, command_line_.trajectory_format); !streaming) {
            results.end = streaming;
            return results;
        }
    }
    results.summary.set_source(source_name, {});
    Timestamp summary_written = clock_.now();
    const auto write_summary = [&] {
        if (command_line_.summary_json_file.empty()) return;
        results.summary.set_loop(budget_->counters(), budget_->budget_ms());
        if (config_.vo.scale.enabled)
            results.summary.set_scale(reporter.last_scale(), wheels_ ? wheels_->name() : std::string());
        if (auto written = results.summary.write_json(command_line_.summary_json_file); !written)
            log::error(kLog, written.message());
        summary_written = clock_.now();
    };
    write_summary();

    FrameHandoff handoff;
    ProgressBar progress("frames", command_line_.progress);
    // The run's CPU and wall time count from here: opening the source and building the pipeline are not the loop's.
    const Timestamp loop_started = clock_.now();
    const double cpu_seconds_at_start = process_cpu_seconds();
    // A replay's images must be of the calibration's size (a live camera's mode is checked when it opens).
    const auto image_size = command_line_.pace == Pace::live
                                ? std::nullopt
                                : std::optional<std::pair<int, int>>({calibration_.width, calibration_.height});
    CaptureThread capture(std::move(source_), *ring_writer_, handoff, command_line_.pace, clock_, image_size);
    publish_config();
    Timestamp config_published = clock_.now();
    while (true) {
        const SignalRequests signals = take_pending_signals();
        if (signals.statistics) log::info(kLog, reporter.statistics(clock_.now()));
        if (signals.reload) reload_config(command_line_, config_, loop, reporter);
        if (signals.reload || seconds_between(clock_.now(), config_published) >= kConfigRepeatS) {
            publish_config();
            config_published = clock_.now();
        }
        if (signals.stop) {
            log::info(kLog, std::string(signals.stop_signal == SIGINT ? "SIGINT" : "SIGTERM") + ": stopping");
            break;
        }
        // Read before the ring: when the capture thread had finished by now, every frame it wrote is in the ring.
        const CaptureState capture_state = handoff.state();
        loop.update_capture(capture_state);
        const bool processed = loop.process_newest();
        if (processed) handoff.taken(loop.frames_consumed());
        reporter.tick(clock_.now());
        progress.update(static_cast<std::uint64_t>(budget_->counters().captured), total_frames);
        if (clock_.now().ns - summary_written.ns >= kSummaryPeriodNs) write_summary();
        if (!processed) {
            if (capture_state.finished) break;
            handoff.wait_written(loop.frames_consumed(), kIdleWait);
        }
    }

    // The last frames' annotations are out before the last status counts them.
    for (AnnotationWorker* worker : {preview_.get(), annotated_replay_.get()})
        if (worker) worker->drain();
    reporter.finish(clock_.now());
    handoff.stop();
    capture.join();
    progress.finish();
    RunSummary& summary = results.summary;
    summary.set_source(capture.source().name(), capture.source().counters());
    summary.set_loop(budget_->counters(), budget_->budget_ms());
    if (config_.vo.scale.enabled) summary.set_scale(reporter.last_scale(), wheels_ ? wheels_->name() : std::string());
    summary.set_process({seconds_between(clock_.now(), loop_started), process_cpu_seconds() - cpu_seconds_at_start,
                         process_peak_rss_bytes()});
    summary.set_complete();
    if (preview_) summary.set_preview(preview_->counters());
    if (annotated_replay_) summary.set_annotated_replay(annotated_replay_->counters());
    results.end = handoff.state().end;
    return results;
}

}  // namespace kuupvo::daemon
