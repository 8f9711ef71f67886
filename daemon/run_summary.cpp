#include "daemon/run_summary.hpp"

#include <algorithm>
#include <cstdio>
#include <sstream>

namespace kuupvo::daemon {

void RunSummary::add(const vo::Odometry& odometry) {
    ++frames_;
    switch (odometry.state) {
        case vo::TrackingState::tracking: ++tracked_; break;
        case vo::TrackingState::lost: ++lost_; break;
        case vo::TrackingState::initialising: ++initialising_; break;
    }
    if (odometry.has_pose) ++with_pose_;
    if (odometry.keyframe) ++keyframes_;
    resets_ = odometry.reset_counter;
    const vo::StageTimes& t = odometry.times;
    const double values[5] = {t.preprocess_ms, t.features_ms, t.matching_ms, t.motion_ms, t.total_ms};
    for (std::size_t i = 0; i < 5; ++i) stage_ms_[i].push_back(values[i]);
}

void RunSummary::set_loop(const LoopCounters& counters, double budget_ms) {
    loop_ = counters;
    budget_ms_ = budget_ms;
}

void RunSummary::set_source(const std::string& name, const capture::FrameSourceCounters& counters) {
    source_ = name;
    source_counters_ = counters;
}

void RunSummary::set_scale(const vo::MetricOdometry& last, const std::string& wheel_source) {
    scale_ = last;
    wheel_source_ = wheel_source;
}

double RunSummary::mean_ms(std::size_t stage) const {
    const auto& v = stage_ms_[stage];
    if (v.empty()) return 0;
    double sum = 0;
    for (double x : v) sum += x;
    return sum / static_cast<double>(v.size());
}

double RunSummary::median_ms(std::size_t stage) const {
    std::vector<double> v = stage_ms_[stage];
    if (v.empty()) return 0;
    const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
    std::nth_element(v.begin(), mid, v.end());
    return *mid;
}

std::string RunSummary::report() const {
    std::ostringstream out;
    char line[400];
    out << "kuupvod replay summary\n";
    out << "  source            " << source_ << "\n";
    std::snprintf(line, sizeof line,
                  "  loop              %lld captured = %lld processed + %lld dropped; %lld overruns of the %.1f ms "
                  "budget\n",
                  static_cast<long long>(loop_.captured), static_cast<long long>(loop_.processed),
                  static_cast<long long>(loop_.dropped), static_cast<long long>(loop_.overruns), budget_ms_);
    out << line;
    std::snprintf(line, sizeof line,
                  "  frames            %llu processed, %llu unreadable images skipped\n"
                  "  tracking          %llu tracked, %llu lost, %llu initialising; %llu with a pose (%.1f%%)\n"
                  "  keyframes         %llu\n"
                  "  firewall resets   %u\n",
                  static_cast<unsigned long long>(frames_),
                  static_cast<unsigned long long>(source_counters_.images_skipped),
                  static_cast<unsigned long long>(tracked_), static_cast<unsigned long long>(lost_),
                  static_cast<unsigned long long>(initialising_), static_cast<unsigned long long>(with_pose_),
                  frames_ ? 100.0 * static_cast<double>(with_pose_) / static_cast<double>(frames_) : 0.0,
                  static_cast<unsigned long long>(keyframes_), resets_);
    out << line;
    if (scale_) {
        std::snprintf(line, sizeof line,
                      "  scale             %.6g m per VO unit, %s, from %s (%d camera-height, %d wheel "
                      "measurements in the window), relative uncertainty %.2f%%\n",
                      scale_->metres_per_unit, scale_->scale_is_metric ? "metric" : "not yet metric",
                      std::string(vo::scale_source_name(scale_->source)).c_str(), scale_->height_measurements,
                      scale_->wheel_measurements, 100.0 * scale_->relative_sigma);
        out << line;
        out << "  wheel odometry    " << (wheel_source_.empty() ? "none" : wheel_source_) << "\n";
        if (!wheel_source_.empty()) {
            out << "  slip episodes     " << slip_episodes_.size();
            for (const auto& [start, end] : slip_episodes_) {
                std::snprintf(line, sizeof line, " [%.2f, %.2f] s", start.seconds(), end.seconds());
                out << line;
            }
            out << "\n";
        }
    }
    out << "  ms per frame      mean   median\n";
    for (std::size_t i = 0; i < 5; ++i) {
        std::snprintf(line, sizeof line, "    %-14s %7.2f %8.2f\n", kStageNames[i], mean_ms(i), median_ms(i));
        out << line;
    }
    return out.str();
}

}  // namespace kuupvo::daemon
