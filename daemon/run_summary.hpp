#pragma once
// The summary kuupvod prints at the end of a run: the loop's frame counts, the VO's tracking counts, the per-stage
// times, the latency from frame to pose and the process's CPU and memory; also as JSON (--summary-json) for scripts
// such as make bench.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "capture/frame_source.hpp"
#include "common/result.hpp"
#include "daemon/annotation_worker.hpp"
#include "daemon/frame_budget.hpp"
#include "daemon/process_stats.hpp"
#include "vo/pipeline.hpp"

namespace kuupvo::daemon {

/// Mean, standard deviation, median and 99th percentile of a set of durations; all 0 for none.
struct SampleStats {
    double mean = 0, stddev = 0, median = 0, p99 = 0;
    std::uint64_t count = 0;
};

/// Durations [ms] summarised in constant memory, as a daemon that runs for days must not keep every frame's: the
/// mean and (population) standard deviation exactly, the percentiles from a histogram of 1 % wide bins, within
/// 0.5 % of the nearest-rank value and never outside the smallest and largest sample.
class DurationStats {
public:
    void add(double ms);
    SampleStats stats() const;

private:
    static constexpr double kSmallestMs = 1e-3;  ///< the first bin's lower edge; smaller samples land in it
    static constexpr double kBinRatio = 1.01;
    static constexpr std::size_t kBins = 1900;  ///< up to 1e-3 * 1.01^1900 ms, about 160 s; larger land in the last
    std::vector<std::uint32_t> bins_;
    std::uint64_t count_ = 0;
    double mean_ = 0, m2_ = 0, min_ = 0, max_ = 0;  ///< Welford's running mean and sum of squared deviations
};

/// Counts and per-stage times over a run.
class RunSummary {
public:
    /// One processed frame: its counts from `odometry`, its stage times from `times` (the odometry's, plus what the
    /// loop ran for it after its pose was out).
    void add(const vo::Odometry& odometry);
    /// The time from a frame's capture (live) or its entry into the frame ring (replay) to its pose's publication.
    void add_latency_ms(double ms) { latency_ms_.add(ms); }
    /// One of the frames added, tracked by the VO but its pose withheld until the scale's first measurement.
    void add_awaiting_scale() { ++awaiting_scale_; }
    void set_process(const ProcessTotals& totals) { process_ = totals; }
    void set_source(const std::string& name, const capture::FrameSourceCounters& counters);
    /// The loop's totals at the end of the run.
    void set_loop(const LoopCounters& counters, double budget_ms);
    /// The scale estimator's state after the last frame, and where its wheel readings came from ("" for none).
    void set_scale(const vo::MetricOdometry& last, const std::string& wheel_source);
    /// A slip episode detected from `start` to `end` (capture times of its first and last frames).
    void add_slip_episode(Timestamp start, Timestamp end) { slip_episodes_.push_back({start, end}); }
    /// The annotated preview's and the annotated replay's totals, for those that ran.
    void set_preview(const AnnotationWorker::Counters& counters) { preview_ = counters; }
    void set_annotated_replay(const AnnotationWorker::Counters& counters) { annotated_replay_ = counters; }
    const std::vector<std::pair<Timestamp, Timestamp>>& slip_episodes() const { return slip_episodes_; }

    std::uint64_t frames() const { return frames_; }
    std::uint64_t tracked() const { return tracked_; }
    std::uint64_t with_pose() const { return with_pose_; }
    std::uint64_t keyframes() const { return keyframes_; }
    std::uint32_t resets() const { return resets_; }
    /// One stage's times over all frames [ms].
    SampleStats stage_stats(vo::Stage stage) const { return stage_ms_[static_cast<std::size_t>(stage)].stats(); }
    SampleStats latency_stats() const { return latency_ms_.stats(); }

    /// The run has ended: to_json() says "complete": true from now on (a summary written while it runs says false,
    /// and its source counters are not filled in yet).
    void set_complete() { complete_ = true; }
    /// to_json() into `file`, replacing it at once (a temporary file beside it, renamed), so a reader never sees
    /// half a summary, even when the process dies while writing.
    Status write_json(const std::string& file) const;

    /// A readable multi-line report.
    std::string report() const;
    /// Everything in the report, as JSON with units in the key names.
    nlohmann::ordered_json to_json() const;

private:
    /// The rules that made keyframes, by name, with their keyframe counts, in the enum's order.
    std::vector<std::pair<std::string, std::uint64_t>> keyframes_by_rule() const;

    std::string source_;
    capture::FrameSourceCounters source_counters_;
    LoopCounters loop_;
    double budget_ms_ = 0;
    std::uint64_t frames_ = 0, tracked_ = 0, with_pose_ = 0, lost_ = 0, initialising_ = 0, keyframes_ = 0;
    std::uint64_t orientation_only_ = 0;  ///< frames before the map with an orientation and no measured translation
    std::uint64_t awaiting_scale_ = 0;    ///< of the initialising frames, those tracked but awaiting the first scale
    std::uint32_t resets_ = 0;
    std::array<std::uint64_t, vo::kKeyframeRuleCount> keyframes_by_rule_{};  ///< indexed by vo::KeyframeRule
    std::array<DurationStats, vo::kStageCount> stage_ms_;
    DurationStats latency_ms_;
    ProcessTotals process_;
    std::optional<vo::MetricOdometry> scale_;
    std::string wheel_source_;
    std::vector<std::pair<Timestamp, Timestamp>> slip_episodes_;
    bool complete_ = false;
    std::optional<AnnotationWorker::Counters> preview_, annotated_replay_;
};

}  // namespace kuupvo::daemon
