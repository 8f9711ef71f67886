#include "daemon/loop_status.hpp"

#include <algorithm>
#include <cstdio>

namespace kuupvo::daemon {

DaemonState daemon_state(const std::optional<vo::TrackingState>& last_frame, capture::CameraLink link) {
    if (link != capture::CameraLink::streaming) return DaemonState::camera_lost;
    if (!last_frame) return DaemonState::starting;
    switch (*last_frame) {
        case vo::TrackingState::initialising: return DaemonState::initialising;
        case vo::TrackingState::tracking: return DaemonState::tracking;
        case vo::TrackingState::lost: return DaemonState::lost;
        case vo::TrackingState::orientation_only: return DaemonState::orientation_only;
    }
    return DaemonState::lost;
}

void StatusPeriod::add(const vo::StageTimes& t) {
    for (std::size_t i = 0; i < vo::kStageCount; ++i) sum_ms_.ms[i] += t.ms[i];
    ++frames_;
}

void StatusPeriod::add_latency_ms(double ms) {
    ++latency_count_;
    latency_sum_ms_ += ms;
    latency_max_ms_ = std::max(latency_max_ms_, ms);
}

vo::StageTimes StatusPeriod::mean_stage_ms() const {
    vo::StageTimes mean;
    if (frames_ == 0) return mean;
    for (std::size_t i = 0; i < vo::kStageCount; ++i) mean.ms[i] = sum_ms_.ms[i] / static_cast<double>(frames_);
    return mean;
}

double StatusPeriod::fps(Timestamp now) const {
    const double seconds = seconds_between(now, start_);
    return frames_ > 0 && seconds > 0 ? static_cast<double>(frames_) / seconds : 0.0;
}

void StatusPeriod::restart(Timestamp now) {
    start_ = now;
    frames_ = 0;
    sum_ms_ = vo::StageTimes{};
    latency_count_ = 0;
    latency_sum_ms_ = latency_max_ms_ = 0;
}

namespace {
// Keyframes come several times a second while the rover drives: a scale held longer than this is worth a mention.
constexpr float kMentionHeldAfterS = 1.0f;

std::string scale_text(const kuupvo::status_t& scale) {
    static constexpr const char* kSourceNames[] = {"none", "camera height", "wheels", "fused"};
    if (scale.scale_source == kuupvo::status_t::SCALE_SOURCE_NONE) return "";
    char text[160];
    const bool sigma_known = scale.scale_relative_sigma < 1e29f;
    int n = std::snprintf(text, sizeof text, "; scale %.4g m/unit", scale.metres_per_vo_unit);
    if (sigma_known) n += std::snprintf(text + n, sizeof text - n, " +-%.1f %%", 100.0 * scale.scale_relative_sigma);
    n += std::snprintf(text + n, sizeof text - n, " %s, %s", kSourceNames[scale.scale_source],
                       scale.scale_is_metric          ? "metric"
                       : scale.scale_sources_disagree ? "not metric"
                                                      : "not metric yet");
    if (scale.scale_held_s >= kMentionHeldAfterS)
        n += std::snprintf(text + n, sizeof text - n, ", held %.1f s", static_cast<double>(scale.scale_held_s));
    if (scale.scale_sources_disagree)
        n += std::snprintf(text + n, sizeof text - n, ", wheels disagree with the camera height");
    if (scale.slipping)
        std::snprintf(text + n, sizeof text - n, "; slipping %.0f %%", 100.0 * static_cast<double>(scale.slip_ratio));
    return text;
}
}  // namespace

std::string status_line(const kuupvo::status_t& report, double fps) {
    // Indexed by status_t's STATE_ values; a value from a newer sender reads as unknown rather than out of bounds.
    static constexpr const char* kStateNames[] = {
        "starting", "initialising", "tracking", "lost", "camera lost", "stopping", "orientation only (no map yet)"};
    constexpr int kStateCount = static_cast<int>(sizeof kStateNames / sizeof kStateNames[0]);
    const char* state = report.state >= 0 && report.state < kStateCount ? kStateNames[report.state] : "unknown";
    char line[256];
    std::snprintf(line, sizeof line,
                  "%s: %.1f fps; %lld captured = %lld processed + %lld dropped; %lld overruns of %.1f ms; "
                  "%.1f ms/frame, latency %.1f ms; shedding %d",
                  state, fps, static_cast<long long>(report.frames_captured),
                  static_cast<long long>(report.frames_processed), static_cast<long long>(report.frames_dropped),
                  static_cast<long long>(report.overruns), static_cast<double>(report.loop_budget_ms),
                  static_cast<double>(report.total_ms), static_cast<double>(report.latency_mean_ms),
                  report.load_shedding_level);
    return line + scale_text(report);
}

}  // namespace kuupvo::daemon
