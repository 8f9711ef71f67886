#include "daemon/loop_reporter.hpp"

#include <cstdio>

#include "daemon/lcm_messages.hpp"

namespace kuupvo::daemon {

namespace {
constexpr const char* kLog = "loop";

std::int64_t period_ns(double hz) { return static_cast<std::int64_t>(1e9 / hz); }
}  // namespace

LoopReporter::LoopReporter(SystemdNotifier& notifier, ipc::LcmPublisher* lcm, RunSummary& summary,
                           const FrameBudget& budget, double status_hz, Timestamp started)
    : notifier_(notifier),
      lcm_(lcm),
      summary_(summary),
      budget_(budget),
      status_period_ns_(period_ns(status_hz)),
      started_(started),
      period_(started) {}

void LoopReporter::frame_processed(const vo::Odometry& odometry, const std::string& untracked_reason, double latency_ms,
                                   Timestamp now) {
    const vo::OutputPose out = vo::output_pose(odometry);
    if (out.state != vo::TrackingState::tracking && !untracked_reason.empty()) {
        // Why frames are not tracked (a wrong calibration, too little texture) must show, but not once a frame.
        std::uint64_t withheld = 0;
        if (untracked_reports_.allow(now.seconds(), withheld)) {
            log::write(out.state == vo::TrackingState::lost ? log::Level::warn : log::Level::info, kLog,
                       log::str("frame ", odometry.sequence, " ", vo::state_name(out.state), ": ", untracked_reason,
                                withheld ? log::str(" (", withheld, " more untracked frames since the last report)")
                                         : std::string()));
        }
    }
    last_state_ = out.state;
    last_features_ = odometry.features;
    last_inliers_ = odometry.inliers;
    if (odometry.keyframe) last_keyframe_rule_ = std::string(vo::rule_name(odometry.keyframe_rule));
    if (odometry.metric) note_scale(odometry);
    period_.add(odometry.times);
    period_.add_latency_ms(latency_ms);
    if (!ready_sent_) send_ready("first frame processed: ready");
}

void LoopReporter::note_scale(const vo::Odometry& odometry) {
    const vo::MetricOdometry& metric = *odometry.metric;
    last_scale_ = metric;
    if (metric.awaiting_scale) {
        summary_.add_awaiting_scale();
        if (frames_awaiting_scale_++ == 0)
            log::info(kLog, log::str("frame ", odometry.sequence,
                                     ": tracking; its pose waits for the scale's first "
                                     "measurement (vo.scale.first_scale_wait_s at most)"));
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
        summary_.add_slip_episode(*slip_started_, last_slip_frame_);
        slip_started_.reset();
    }
}

void LoopReporter::publish_failed(const std::string& message, Timestamp now) {
    ++publish_failures_;
    publish_warnings_.warn(now.seconds(), kLog, message);
}

void LoopReporter::send_ready(const char* why) {
    log::info(kLog, why);
    notifier_.ready();
    ready_sent_ = true;
}

void LoopReporter::tick(Timestamp now) {
    const bool camera_away = capture_.link.link != capture::CameraLink::streaming && capture_.camera_waits > 0;
    if (!ready_sent_ && camera_away) send_ready("no camera yet: ready, reporting camera lost until it streams");
    if (!next_status_ || now >= *next_status_) {
        publish_status(now, daemon_state(last_state_, capture_.link.link));
        next_status_ = Timestamp::from_ns(now.ns + status_period_ns_);
    }
    notifier_.watchdog(now, static_cast<std::uint64_t>(budget_.counters().processed) + capture_.camera_waits);
}

void LoopReporter::set_status_hz(double status_hz) {
    status_period_ns_ = period_ns(status_hz);
    if (next_status_) next_status_ = Timestamp::from_ns(period_.start().ns + status_period_ns_);
}

void LoopReporter::publish_status(Timestamp now, DaemonState state) {
    const LoopCounters& counters = budget_.counters();
    kuupvo::status_t message{};
    message.publish_time_us = now.microseconds();
    message.state = static_cast<std::int8_t>(state);
    message.frames_captured = counters.captured;
    message.frames_processed = counters.processed;
    message.frames_dropped = counters.dropped;
    message.overruns = counters.overruns;
    message.loop_budget_ms = static_cast<float>(budget_.budget_ms());
    const vo::StageTimes mean = period_.mean_stage_ms();
    message.preprocess_ms = static_cast<float>(mean[vo::Stage::preprocess]);
    message.features_ms = static_cast<float>(mean[vo::Stage::features]);
    message.matching_ms = static_cast<float>(mean[vo::Stage::matching]);
    message.motion_ms = static_cast<float>(mean[vo::Stage::motion]);
    message.total_ms = static_cast<float>(mean[vo::Stage::total]);
    message.latency_mean_ms = static_cast<float>(period_.mean_latency_ms());
    message.latency_max_ms = static_cast<float>(period_.max_latency_ms());
    message.feature_count = last_features_;
    message.inlier_count = last_inliers_;
    message.keyframes = static_cast<std::int64_t>(summary_.keyframes());
    message.last_keyframe_rule = last_keyframe_rule_;
    message.load_shedding_level = budget_.shedding_level();
    if (auto usage = process_stats_.sample(now)) {
        message.cpu_percent = static_cast<float>(usage->cpu_percent);
        message.rss_bytes = usage->rss_bytes;
    }
    set_scale_fields(last_scale_, message);
    message.wheel_readings_rejected += static_cast<std::int64_t>(wheel_feed_rejected_);
    if (preview_) {
        const AnnotationWorker::Counters previews = preview_->counters();
        message.previews_published = static_cast<std::int64_t>(previews.written);
        message.previews_dropped = static_cast<std::int64_t>(previews.dropped);
    }
    message.message = status_line(message, period_.fps(now));
    if (state == DaemonState::camera_lost && !capture_.link.detail.empty())
        message.message += "; camera: " + capture_.link.detail;
    period_.restart(now);

    if (lcm_) {
        if (auto sent = lcm_->publish_status(message); !sent) publish_failed(sent.message(), now);
    }
    notifier_.status(message.message);
}

void LoopReporter::finish(Timestamp now) {
    if (slip_started_) {
        summary_.add_slip_episode(*slip_started_, last_slip_frame_);
        slip_started_.reset();
    }
    publish_status(now, DaemonState::stopping);
    notifier_.stopping();
}

std::string LoopReporter::statistics(Timestamp now) const {
    const LoopCounters& c = budget_.counters();
    const RunSummary& s = summary_;
    const double uptime_s = seconds_between(now, started_);
    const auto mean = [&s](vo::Stage stage) { return s.stage_stats(stage).mean; };
    char line[400];
    std::snprintf(line, sizeof line,
                  "statistics after %.1f s: %lld captured = %lld processed + %lld dropped, %lld overruns of the "
                  "%.1f ms budget, shedding level %d; %.1f fps; ms per frame (mean): preprocess %.1f, features %.1f, "
                  "matching %.1f, motion %.1f, total %.1f; %llu tracked, %llu keyframes, %u firewall resets; "
                  "%llu LCM publish failures",
                  uptime_s, static_cast<long long>(c.captured), static_cast<long long>(c.processed),
                  static_cast<long long>(c.dropped), static_cast<long long>(c.overruns), budget_.budget_ms(),
                  budget_.shedding_level(), uptime_s > 0 ? static_cast<double>(c.processed) / uptime_s : 0.0,
                  mean(vo::Stage::preprocess), mean(vo::Stage::features), mean(vo::Stage::matching),
                  mean(vo::Stage::motion), mean(vo::Stage::total), static_cast<unsigned long long>(s.tracked()),
                  static_cast<unsigned long long>(s.keyframes()), s.resets(),
                  static_cast<unsigned long long>(publish_failures_));
    return line;
}

}  // namespace kuupvo::daemon
