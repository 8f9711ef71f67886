#include "daemon/run_summary.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>

#include "common/text_file.hpp"

namespace kuupvo::daemon {

void DurationStats::add(double ms) {
    if (bins_.empty()) bins_.assign(kBins, 0);
    const double bin = ms > kSmallestMs ? std::log(ms / kSmallestMs) / std::log(kBinRatio) : 0.0;
    ++bins_[std::min(kBins - 1, static_cast<std::size_t>(bin))];
    min_ = count_ == 0 ? ms : std::min(min_, ms);
    max_ = count_ == 0 ? ms : std::max(max_, ms);
    ++count_;
    const double delta = ms - mean_;
    mean_ += delta / static_cast<double>(count_);
    m2_ += delta * (ms - mean_);
}

SampleStats DurationStats::stats() const {
    SampleStats s;
    s.count = count_;
    if (count_ == 0) return s;
    s.mean = mean_;
    s.stddev = std::sqrt(m2_ / static_cast<double>(count_));
    // Nearest rank: the bin holding the k-th smallest sample, k = ceil(p * count), read at its geometric centre.
    const auto percentile = [&](double p) {
        const auto k =
            std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::ceil(p * static_cast<double>(count_))));
        std::uint64_t seen = 0;
        std::size_t bin = 0;
        for (; bin + 1 < kBins; ++bin) {
            seen += bins_[bin];
            if (seen >= k) break;
        }
        // The first and last bins are open-ended (everything below 1 us, everything beyond): their extremes.
        if (bin == 0) return min_;
        if (bin + 1 == kBins) return max_;
        const double centre = kSmallestMs * std::pow(kBinRatio, static_cast<double>(bin) + 0.5);
        return std::clamp(centre, min_, max_);
    };
    s.median = percentile(0.5);
    s.p99 = percentile(0.99);
    return s;
}

void RunSummary::add(const vo::Odometry& odometry) {
    ++frames_;
    // As the pose went out: a pose withheld for want of a first scale counts as initialising.
    const vo::OutputPose out = vo::output_pose(odometry);
    switch (out.state) {
        case vo::TrackingState::tracking: ++tracked_; break;
        case vo::TrackingState::lost: ++lost_; break;
        case vo::TrackingState::initialising: ++initialising_; break;
        case vo::TrackingState::orientation_only: ++orientation_only_; break;
    }
    if (out.has_pose) ++with_pose_;
    if (odometry.keyframe) {
        ++keyframes_;
        ++keyframes_by_rule_[static_cast<std::size_t>(odometry.keyframe_rule)];
    }
    resets_ = odometry.reset_counter;
    for (std::size_t i = 0; i < vo::kStageCount; ++i) stage_ms_[i].add(odometry.times.ms[i]);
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

std::vector<std::pair<std::string, std::uint64_t>> RunSummary::keyframes_by_rule() const {
    std::vector<std::pair<std::string, std::uint64_t>> counts;
    for (std::size_t rule = 0; rule < keyframes_by_rule_.size(); ++rule)
        if (keyframes_by_rule_[rule] > 0)
            counts.emplace_back(vo::rule_name(static_cast<vo::KeyframeRule>(rule)), keyframes_by_rule_[rule]);
    return counts;
}

std::string RunSummary::report() const {
    // " (median_distance 12, match_ratio 3)" after the keyframe count.
    std::string rules;
    for (const auto& [rule, count] : keyframes_by_rule())
        rules += (rules.empty() ? " (" : ", ") + rule + " " + std::to_string(count);
    if (!rules.empty()) rules += ")";
    const std::string awaiting =
        awaiting_scale_ > 0 ? " (" + std::to_string(awaiting_scale_) + " tracked, awaiting the first scale)" : "";
    const std::string oriented = orientation_only_ > 0 ? ", " + std::to_string(orientation_only_) +
                                                             " orientation only (no map yet: translation not known)"
                                                       : "";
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
                  "  tracking          %llu tracked, %llu lost, %llu initialising%s%s; %llu with a pose (%.1f%%)\n"
                  "  keyframes         %llu%s\n"
                  "  firewall resets   %u\n",
                  static_cast<unsigned long long>(frames_),
                  static_cast<unsigned long long>(source_counters_.images_skipped),
                  static_cast<unsigned long long>(tracked_), static_cast<unsigned long long>(lost_),
                  static_cast<unsigned long long>(initialising_), awaiting.c_str(), oriented.c_str(),
                  static_cast<unsigned long long>(with_pose_),
                  frames_ ? 100.0 * static_cast<double>(with_pose_) / static_cast<double>(frames_) : 0.0,
                  static_cast<unsigned long long>(keyframes_), rules.c_str(), resets_);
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
    out << "  ms per frame      mean      std   median      p99\n";
    for (const vo::Stage stage : vo::kStages) {
        const SampleStats t = stage_stats(stage);
        std::snprintf(line, sizeof line, "    %-14s %7.2f %8.2f %8.2f %8.2f\n",
                      std::string(vo::stage_name(stage)).c_str(), t.mean, t.stddev, t.median, t.p99);
        out << line;
    }
    const SampleStats latency = latency_stats();
    if (latency.count > 0) {
        std::snprintf(line, sizeof line,
                      "  latency           %.2f ms median, %.2f ms p99 (frame to pose publication)\n", latency.median,
                      latency.p99);
        out << line;
    }
    if (preview_) {
        std::snprintf(line, sizeof line,
                      "  preview           %llu published, %llu dropped (still drawing), %llu failed\n",
                      static_cast<unsigned long long>(preview_->written),
                      static_cast<unsigned long long>(preview_->dropped),
                      static_cast<unsigned long long>(preview_->failed));
        out << line;
    }
    if (annotated_replay_) {
        std::snprintf(line, sizeof line, "  annotated replay  %llu frames written, %llu failed\n",
                      static_cast<unsigned long long>(annotated_replay_->written),
                      static_cast<unsigned long long>(annotated_replay_->failed));
        out << line;
    }
    if (process_.wall_seconds > 0) {
        std::snprintf(line, sizeof line,
                      "  process           %.2f s wall, %.2f s CPU (%.0f%% of one core), peak RSS %.1f MiB\n",
                      process_.wall_seconds, process_.cpu_seconds, 100.0 * process_.cpu_seconds / process_.wall_seconds,
                      static_cast<double>(process_.peak_rss_bytes) / (1024.0 * 1024.0));
        out << line;
    }
    return out.str();
}

namespace {
nlohmann::ordered_json stats_json(const SampleStats& s) {
    return {{"mean", s.mean}, {"stddev", s.stddev}, {"median", s.median}, {"p99", s.p99}, {"count", s.count}};
}
}  // namespace

nlohmann::ordered_json RunSummary::to_json() const {
    nlohmann::ordered_json j;
    j["complete"] = complete_;
    j["source"] = source_;
    j["loop"] = {{"captured", loop_.captured},
                 {"processed", loop_.processed},
                 {"dropped", loop_.dropped},
                 {"overruns", loop_.overruns},
                 {"budget_ms", budget_ms_}};
    j["frames"] = frames_;
    j["images_skipped"] = source_counters_.images_skipped;
    j["tracking"] = {{"tracked", tracked_},
                     {"lost", lost_},
                     {"initialising", initialising_},
                     {"awaiting_scale", awaiting_scale_},
                     {"orientation_only", orientation_only_},
                     {"with_pose", with_pose_},
                     {"keyframes", keyframes_},
                     {"firewall_resets", resets_}};
    nlohmann::ordered_json rules = nlohmann::ordered_json::object();
    for (const auto& [rule, count] : keyframes_by_rule()) rules[rule] = count;
    j["tracking"]["keyframes_by_rule"] = rules;
    nlohmann::ordered_json stages;
    for (const vo::Stage stage : vo::kStages)
        stages[std::string(vo::stage_name(stage))] = stats_json(stage_stats(stage));
    j["stage_ms"] = stages;
    j["latency_ms"] = stats_json(latency_stats());
    j["process"] = {{"wall_s", process_.wall_seconds},
                    {"cpu_s", process_.cpu_seconds},
                    {"cpu_percent_of_one_core",
                     process_.wall_seconds > 0 ? 100.0 * process_.cpu_seconds / process_.wall_seconds : 0.0},
                    {"peak_rss_bytes", process_.peak_rss_bytes}};
    if (scale_) {
        j["scale"] = {{"metres_per_vo_unit", scale_->metres_per_unit},
                      {"scale_is_metric", scale_->scale_is_metric},
                      {"source", std::string(vo::scale_source_name(scale_->source))},
                      {"relative_sigma", scale_->relative_sigma},
                      {"wheel_odometry", wheel_source_},
                      {"wheel_readings_rejected", scale_->wheel_readings_rejected},
                      {"disagreements_with_camera_height", scale_->scale_disagreements}};
        nlohmann::ordered_json episodes = nlohmann::ordered_json::array();
        for (const auto& [start, end] : slip_episodes_)
            episodes.push_back({{"start_s", start.seconds()}, {"end_s", end.seconds()}});
        j["scale"]["slip_episodes"] = episodes;
    }
    if (preview_)
        j["preview"] = {{"published", preview_->written}, {"dropped", preview_->dropped}, {"failed", preview_->failed}};
    if (annotated_replay_)
        j["annotated_replay"] = {{"written", annotated_replay_->written}, {"failed", annotated_replay_->failed}};
    return j;
}

}  // namespace kuupvo::daemon

namespace kuupvo::daemon {

Status RunSummary::write_json(const std::string& file) const {
    const std::string temporary = file + ".tmp";
    if (auto written = write_text_file(temporary, to_json().dump(2) + "\n"); !written) return written;
    if (std::rename(temporary.c_str(), file.c_str()) != 0) {
        const std::string why = std::strerror(errno);
        std::remove(temporary.c_str());
        return make_error("cannot write " + file + ": " + why);
    }
    return {};
}

}  // namespace kuupvo::daemon
