#include "daemon/vo_loop.hpp"

#include <algorithm>
#include <cstdio>

namespace kuupvo::daemon {

namespace {
constexpr const char* kLog = "loop";

std::int64_t period_ns(double hz) { return static_cast<std::int64_t>(1e9 / hz); }
}  // namespace

VoLoop::VoLoop(ipc::FrameRingReader& ring, vo::Pipeline& pipeline, FrameBudget budget, double status_hz,
               VoLoopSinks sinks, Clock clock, VoLoopScale scale, LatencyOrigin latency_origin)
    : ring_(ring),
      pipeline_(pipeline),
      budget_(std::move(budget)),
      status_period_ns_(period_ns(status_hz)),
      sinks_(sinks),
      clock_(std::move(clock)),
      scale_(scale),
      latency_origin_(latency_origin),
      started_(clock_()),
      period_(started_) {
    // The ring is read from its start, so frames written before the first read count as dropped, not as unseen.
    budget_.start_at(0);
}

void VoLoop::update_capture(const CaptureState& capture) { capture_ = capture; }

bool VoLoop::process_newest() {
    std::uint64_t skipped = 0;
    if (ring_.read_newest(frame_, &skipped) != ipc::FrameRingReader::Read::frame) return false;
    const std::uint64_t ring_index = frames_consumed_ + skipped;
    frames_consumed_ = ring_index + 1;
    process(ring_index);
    return true;
}

void VoLoop::process(std::uint64_t ring_index) {
    budget_.take(static_cast<std::int64_t>(ring_index));
    if (capture_.reconnected_at && *capture_.reconnected_at <= ring_index &&
        reset_for_reconnect_at_ != capture_.reconnected_at) {
        log::info(kLog, "the camera came back: restarting tracking (firewall reset)");
        pipeline_.reset();
        reset_for_reconnect_at_ = capture_.reconnected_at;
    }

    if (scale_.estimator && scale_.wheels) scale_.wheels->feed_until(frame_.capture_time, *scale_.estimator);
    const Timestamp started = clock_();
    const vo::Odometry& vo_odometry = pipeline_.process(frame_);
    const Timestamp finished = clock_();
    const vo::Odometry& odometry = scale_.estimator ? apply_scale(vo_odometry) : vo_odometry;

    if (odometry.state != vo::TrackingState::tracking && !pipeline_.last_error().empty()) {
        // Why frames are not tracked (a wrong calibration, too little texture) must show, but not once a frame.
        std::uint64_t withheld = 0;
        if (untracked_reports_.allow(finished.seconds(), withheld)) {
            log::write(odometry.state == vo::TrackingState::lost ? log::Level::warn : log::Level::info, kLog,
                       log::str("frame ", odometry.sequence, " ", vo::state_name(odometry.state), ": ",
                                pipeline_.last_error(),
                                withheld ? log::str(" (", withheld, " more untracked frames since the last report)")
                                         : std::string()));
        }
    }
    sinks_.trajectory.add(odometry);
    last_state_ = odometry.state;
    last_features_ = odometry.features;
    last_inliers_ = odometry.inliers;
    if (odometry.keyframe) last_keyframe_rule_ = std::string(vo::rule_name(odometry.keyframe_rule));

    const Timestamp publish_time = clock_();
    if (sinks_.lcm) {
        const bool metric = scale_.estimator && scale_.estimator->last().scale_is_metric;
        if (auto sent = sinks_.lcm->publish_pose(pose_report(odometry, publish_time, metric)); !sent) {
            ++publish_failures_;
            publish_warnings_.warn(publish_time.seconds(), kLog, sent.message());
        }
    }
    const Timestamp origin = latency_origin_ == LatencyOrigin::capture_time ? frame_.capture_time : frame_.written_time;
    const double latency_ms = seconds_between(clock_(), origin) * 1e3;
    sinks_.summary.add_latency_ms(latency_ms);
    period_.add_latency_ms(latency_ms);

    // With the pose out, the keyframe's bundle adjustment: the frame's work, in its budget and its motion time.
    const Timestamp refine_started = clock_();
    if (auto refined = pipeline_.refine_map(); !refined)
        refine_warnings_.warn(refine_started.seconds(), kLog, refined.message());
    const Timestamp refine_finished = clock_();
    budget_.finish(started, refine_finished);
    set_pipeline_load();
    vo::StageTimes times = odometry.times;
    const double refine_ms = seconds_between(refine_finished, refine_started) * 1e3;
    times.motion_ms += refine_ms;
    times.total_ms += refine_ms;
    sinks_.summary.add(odometry, times);
    period_.add(times);
    if (!ready_sent_) send_ready("first frame processed: ready");
}

void VoLoop::send_ready(const char* why) {
    log::info(kLog, why);
    sinks_.notifier.ready();
    ready_sent_ = true;
}

const vo::Odometry& VoLoop::apply_scale(const vo::Odometry& odometry) {
    const vo::MetricOdometry& metric = scale_.estimator->update(odometry);
    metric_odometry_ = odometry;
    metric_odometry_.T_w_c = metric.T_w_c;
    if (metric.awaiting_scale) {
        // Its position would be in VO units: consumers see the metric odometry still initialising.
        metric_odometry_.has_pose = false;
        metric_odometry_.state = vo::TrackingState::initialising;
        sinks_.summary.add_awaiting_scale();
        if (frames_awaiting_scale_++ == 0)
            log::info(kLog, log::str("frame ", odometry.sequence, ": tracking; its pose waits for the scale's first "
                                     "measurement (", scale_.estimator->config().first_scale_wait_s, " s at most)"));
    } else if (frames_awaiting_scale_ > 0 && odometry.has_pose) {
        log::info(kLog, log::str("frame ", odometry.sequence, ": poses go out at ", metric.metres_per_unit,
                                 " m per VO unit after ", frames_awaiting_scale_, " frames withheld",
                                 metric.source == vo::ScaleSource::none ? " (no scale measured yet: VO units)" : ""));
        frames_awaiting_scale_ = 0;
    }

    const vo::SlipEstimate& slip = metric.slip;
    if (slip.slipping) {
        if (!slip_started_) {
            slip_started_ = odometry.capture_time;
            log::info(kLog, log::str("wheel slip from ", odometry.capture_time.seconds(), " s: slip ratio ", slip.ratio,
                                     " (wheels ", slip.wheel_distance_m, " m, vision ", slip.visual_distance_m, " m)"));
        }
        last_slip_frame_ = odometry.capture_time;
    } else if (slip_started_) {
        log::info(kLog, log::str("wheel slip ended at ", last_slip_frame_.seconds(), " s"));
        sinks_.summary.add_slip_episode(*slip_started_, last_slip_frame_);
        slip_started_.reset();
    }
    if (sinks_.lcm && scale_.wheels && scale_.estimator->has_wheel_data()) {
        ipc::SlipReport report;
        report.capture_time = odometry.capture_time;
        report.publish_time = clock_();
        report.frame_sequence = static_cast<std::int64_t>(odometry.sequence);
        report.known = slip.known;
        report.slip_ratio = static_cast<float>(slip.ratio);
        report.slipping = slip.slipping;
        report.wheel_distance_m = static_cast<float>(slip.wheel_distance_m);
        report.visual_distance_m = static_cast<float>(slip.visual_distance_m);
        report.window_s = static_cast<float>(scale_.estimator->config().slip.window_s);
        report.scale_is_metric = metric.scale_is_metric;
        report.metres_per_vo_unit = metric.metres_per_unit;
        report.scale_relative_sigma = static_cast<float>(std::min(metric.relative_sigma, 1e30));
        if (auto sent = sinks_.lcm->publish_slip(report); !sent) {
            ++publish_failures_;
            publish_warnings_.warn(report.publish_time.seconds(), kLog, sent.message());
        }
    }
    return metric_odometry_;
}

void VoLoop::set_pipeline_load() {
    const int level = budget_.shedding_level();
    if (level == applied_load_level_) return;
    const int max_level = budget_.load_shedding().max_level;
    pipeline_.set_load_level(level, max_level);
    log::info(kLog, log::str("load shedding level ", level, " of ", max_level));
    applied_load_level_ = level;
}

void VoLoop::tick(Timestamp now) {
    const bool camera_away = capture_.link.link != capture::CameraLink::streaming && capture_.camera_waits > 0;
    if (!ready_sent_ && camera_away) send_ready("no camera yet: ready, reporting camera lost until it streams");
    if (!next_status_ || now >= *next_status_) {
        publish_status(now, daemon_state(last_state_, capture_.link.link));
        next_status_ = Timestamp::from_ns(now.ns + status_period_ns_);
    }
    sinks_.notifier.watchdog(now, static_cast<std::uint64_t>(budget_.counters().processed) + capture_.camera_waits);
}

void VoLoop::publish_status(Timestamp now, ipc::DaemonState state) {
    const LoopCounters& counters = budget_.counters();
    ipc::StatusReport report;
    report.publish_time = now;
    report.state = state;
    report.frames_captured = counters.captured;
    report.frames_processed = counters.processed;
    report.frames_dropped = counters.dropped;
    report.overruns = counters.overruns;
    report.loop_budget_ms = static_cast<float>(budget_.budget_ms());
    report.stage_ms = period_.mean_stage_ms();
    report.latency_mean_ms = static_cast<float>(period_.mean_latency_ms());
    report.latency_max_ms = static_cast<float>(period_.max_latency_ms());
    report.feature_count = last_features_;
    report.inlier_count = last_inliers_;
    report.keyframes = static_cast<std::int64_t>(sinks_.summary.keyframes());
    report.last_keyframe_rule = last_keyframe_rule_;
    report.load_shedding_level = budget_.shedding_level();
    if (auto usage = process_stats_.sample(now)) {
        report.cpu_percent = static_cast<float>(usage->cpu_percent);
        report.rss_bytes = usage->rss_bytes;
    }
    if (scale_.estimator) report.scale = scale_status(scale_.estimator->last());
    report.message = status_line(report, period_.fps(now));
    if (state == ipc::DaemonState::camera_lost && !capture_.link.detail.empty())
        report.message += "; camera: " + capture_.link.detail;
    period_.restart(now);

    if (sinks_.lcm) {
        if (auto sent = sinks_.lcm->publish_status(report); !sent) {
            ++publish_failures_;
            publish_warnings_.warn(now.seconds(), kLog, sent.message());
        }
    }
    sinks_.notifier.status(report.message);
}

Status VoLoop::apply(const LoopConfig& loop, double status_hz) {
    if (auto reconfigured = budget_.reconfigure(loop); !reconfigured) return reconfigured;
    set_pipeline_load();
    status_period_ns_ = period_ns(status_hz);
    // The next status comes one new period after the last one.
    if (next_status_) next_status_ = Timestamp::from_ns(period_.start().ns + status_period_ns_);
    return {};
}

void VoLoop::finish(Timestamp now) {
    if (slip_started_) {
        sinks_.summary.add_slip_episode(*slip_started_, last_slip_frame_);
        slip_started_.reset();
    }
    publish_status(now, ipc::DaemonState::stopping);
    sinks_.notifier.stopping();
}

std::string VoLoop::statistics(Timestamp now) const {
    const LoopCounters& c = budget_.counters();
    const RunSummary& s = sinks_.summary;
    const double uptime_s = seconds_between(now, started_);
    char line[400];
    std::snprintf(line, sizeof line,
                  "statistics after %.1f s: %lld captured = %lld processed + %lld dropped, %lld overruns of the "
                  "%.1f ms budget, shedding level %d; %.1f fps; ms per frame (mean): preprocess %.1f, features %.1f, "
                  "matching %.1f, motion %.1f, total %.1f; %llu tracked, %llu keyframes, %u firewall resets; "
                  "%llu LCM publish failures",
                  uptime_s, static_cast<long long>(c.captured), static_cast<long long>(c.processed),
                  static_cast<long long>(c.dropped), static_cast<long long>(c.overruns), budget_.budget_ms(),
                  budget_.shedding_level(), uptime_s > 0 ? static_cast<double>(c.processed) / uptime_s : 0.0,
                  s.stage_stats(0).mean, s.stage_stats(1).mean, s.stage_stats(2).mean, s.stage_stats(3).mean,
                  s.stage_stats(4).mean,
                  static_cast<unsigned long long>(s.tracked()), static_cast<unsigned long long>(s.keyframes()),
                  s.resets(), static_cast<unsigned long long>(publish_failures_));
    return line;
}

}  // namespace kuupvo::daemon
