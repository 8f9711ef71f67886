#pragma once
// The summary kuupvod prints at the end of a replay: the loop's frame counts, the VO's tracking counts and the
// per-stage times.
#include <cstdint>
#include <optional>
#include <utility>
#include <string>
#include <vector>

#include "capture/frame_source.hpp"
#include "daemon/frame_budget.hpp"
#include "vo/pipeline.hpp"
#include "vo/scale/scale_estimator.hpp"

namespace kuupvo::daemon {

/// Counts and per-stage times over a run.
class RunSummary {
public:
    void add(const vo::Odometry& odometry);
    void set_source(const std::string& name, const capture::FrameSourceCounters& counters);
    /// The loop's totals at the end of the run.
    void set_loop(const LoopCounters& counters, double budget_ms);
    /// The scale estimator's state after the last frame, and where its wheel readings came from ("" for none).
    void set_scale(const vo::MetricOdometry& last, const std::string& wheel_source);
    /// A slip episode detected from `start` to `end` (capture times of its first and last frames).
    void add_slip_episode(Timestamp start, Timestamp end) { slip_episodes_.push_back({start, end}); }
    const std::vector<std::pair<Timestamp, Timestamp>>& slip_episodes() const { return slip_episodes_; }

    std::uint64_t frames() const { return frames_; }
    std::uint64_t tracked() const { return tracked_; }
    std::uint64_t with_pose() const { return with_pose_; }
    std::uint64_t keyframes() const { return keyframes_; }
    std::uint32_t resets() const { return resets_; }
    /// Mean and median of one stage over all frames [ms]; stage is an index into kStageNames.
    double mean_ms(std::size_t stage) const;
    double median_ms(std::size_t stage) const;

    static constexpr const char* kStageNames[5] = {"preprocess", "features", "matching", "motion", "total"};

    /// A readable multi-line report.
    std::string report() const;

private:
    std::string source_;
    capture::FrameSourceCounters source_counters_;
    LoopCounters loop_;
    double budget_ms_ = 0;
    std::uint64_t frames_ = 0, tracked_ = 0, with_pose_ = 0, lost_ = 0, initialising_ = 0, keyframes_ = 0;
    std::uint32_t resets_ = 0;
    std::vector<double> stage_ms_[5];
    std::optional<vo::MetricOdometry> scale_;
    std::string wheel_source_;
    std::vector<std::pair<Timestamp, Timestamp>> slip_episodes_;
};

}  // namespace kuupvo::daemon
