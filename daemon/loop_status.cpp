#include "daemon/loop_status.hpp"

#include <algorithm>
#include <cstdio>

namespace kuupvo::daemon {

ipc::PoseReport pose_report(const vo::Odometry& odometry, Timestamp publish_time, bool scale_is_metric) {
    ipc::PoseReport report;
    report.capture_time = odometry.capture_time;
    report.publish_time = publish_time;
    report.frame_sequence = static_cast<std::int64_t>(odometry.sequence);
    report.T_w_c = odometry.T_w_c;
    switch (odometry.state) {
        case vo::TrackingState::initialising: report.tracking_state = ipc::TrackingState::initialising; break;
        case vo::TrackingState::tracking: report.tracking_state = ipc::TrackingState::tracking; break;
        case vo::TrackingState::lost: report.tracking_state = ipc::TrackingState::lost; break;
    }
    report.scale_is_metric = scale_is_metric;
    report.reset_counter = static_cast<int>(odometry.reset_counter);
    report.is_keyframe = odometry.keyframe;
    report.inlier_count = odometry.inliers;
    report.quality = static_cast<float>(odometry.quality);
    return report;
}

ipc::ScaleStatus scale_status(const vo::MetricOdometry& metric) {
    ipc::ScaleStatus status;
    status.scale_is_metric = metric.scale_is_metric;
    status.metres_per_vo_unit = metric.metres_per_unit;
    status.relative_sigma = static_cast<float>(std::min(metric.relative_sigma, 1e30));
    switch (metric.source) {
        case vo::ScaleSource::none: status.source = ipc::ScaleSource::none; break;
        case vo::ScaleSource::camera_height: status.source = ipc::ScaleSource::camera_height; break;
        case vo::ScaleSource::wheels: status.source = ipc::ScaleSource::wheels; break;
        case vo::ScaleSource::fused: status.source = ipc::ScaleSource::fused; break;
    }
    status.height_measurements = metric.height_measurements;
    status.wheel_measurements = metric.wheel_measurements;
    status.held_s = static_cast<float>(metric.held_s);
    status.slip_known = metric.slip.known;
    status.slip_ratio = static_cast<float>(metric.slip.ratio);
    status.slipping = metric.slip.slipping;
    return status;
}

ipc::DaemonState daemon_state(const std::optional<vo::TrackingState>& last_frame, capture::CameraLink link) {
    if (link != capture::CameraLink::streaming) return ipc::DaemonState::camera_lost;
    if (!last_frame) return ipc::DaemonState::starting;
    switch (*last_frame) {
        case vo::TrackingState::initialising: return ipc::DaemonState::initialising;
        case vo::TrackingState::tracking: return ipc::DaemonState::tracking;
        case vo::TrackingState::lost: return ipc::DaemonState::lost;
    }
    return ipc::DaemonState::lost;
}

void StatusPeriod::add(const vo::StageTimes& t) {
    const double ms[5] = {t.preprocess_ms, t.features_ms, t.matching_ms, t.motion_ms, t.total_ms};
    for (int i = 0; i < 5; ++i) sum_ms_[i] += ms[i];
    ++frames_;
}

void StatusPeriod::add_latency_ms(double ms) {
    ++latency_count_;
    latency_sum_ms_ += ms;
    latency_max_ms_ = std::max(latency_max_ms_, ms);
}

ipc::StageTimesMs StatusPeriod::mean_stage_ms() const {
    if (frames_ == 0) return {};
    const auto mean = [&](int i) { return static_cast<float>(sum_ms_[i] / static_cast<double>(frames_)); };
    return ipc::StageTimesMs{mean(0), mean(1), mean(2), mean(3), mean(4)};
}

double StatusPeriod::fps(Timestamp now) const {
    const double seconds = seconds_between(now, start_);
    return frames_ > 0 && seconds > 0 ? static_cast<double>(frames_) / seconds : 0.0;
}

void StatusPeriod::restart(Timestamp now) {
    start_ = now;
    frames_ = 0;
    for (double& sum : sum_ms_) sum = 0;
    latency_count_ = 0;
    latency_sum_ms_ = latency_max_ms_ = 0;
}

namespace {
// Keyframes come several times a second while the rover drives: a scale held longer than this is worth a mention.
constexpr float kMentionHeldAfterS = 1.0f;

std::string scale_text(const ipc::ScaleStatus& scale) {
    static constexpr const char* kSourceNames[] = {"none", "camera height", "wheels", "fused"};
    if (scale.source == ipc::ScaleSource::none) return "";
    char text[160];
    const bool sigma_known = scale.relative_sigma < 1e29f;
    int n = std::snprintf(text, sizeof text, "; scale %.4g m/unit", scale.metres_per_vo_unit);
    if (sigma_known) n += std::snprintf(text + n, sizeof text - n, " +-%.1f %%", 100.0 * scale.relative_sigma);
    n += std::snprintf(text + n, sizeof text - n, " %s, %s", kSourceNames[static_cast<int>(scale.source)],
                       scale.scale_is_metric ? "metric" : "not metric yet");
    if (scale.held_s >= kMentionHeldAfterS)
        n += std::snprintf(text + n, sizeof text - n, ", held %.1f s", static_cast<double>(scale.held_s));
    if (scale.slipping)
        std::snprintf(text + n, sizeof text - n, "; slipping %.0f %%", 100.0 * static_cast<double>(scale.slip_ratio));
    return text;
}
}  // namespace

std::string status_line(const ipc::StatusReport& report, double fps) {
    static constexpr const char* kStateNames[] = {"starting", "initialising", "tracking",
                                                  "lost",     "camera lost",  "stopping"};
    char line[256];
    std::snprintf(line, sizeof line,
                  "%s: %.1f fps; %lld captured = %lld processed + %lld dropped; %lld overruns of %.1f ms; "
                  "%.1f ms/frame, latency %.1f ms; shedding %d",
                  kStateNames[static_cast<int>(report.state)], fps, static_cast<long long>(report.frames_captured),
                  static_cast<long long>(report.frames_processed), static_cast<long long>(report.frames_dropped),
                  static_cast<long long>(report.overruns), static_cast<double>(report.loop_budget_ms),
                  static_cast<double>(report.stage_ms.total), static_cast<double>(report.latency_mean_ms),
                  report.load_shedding_level);
    return line + scale_text(report.scale);
}

}  // namespace kuupvo::daemon
