#pragma once
// The VO loop's time budget per frame, its drop accounting and its load shedding (DESIGN.md: the budgeted loop).
//
// The loop always takes the newest frame from the ring; every frame between the one it took last and the one it
// takes now was dropped. So, once a taken frame is done, captured = processed + dropped for the frames the loop saw.
// Time is a parameter: the loop passes the start and end of each frame's work on any monotonic clock.
#include <cstdint>

#include "common/config/schema.hpp"
#include "common/result.hpp"
#include "common/timestamp.hpp"

namespace kuupvo::daemon {

/// Each key's meaning, unit and range are in describe() below.
struct LoadSheddingConfig {
    bool enabled = false;
    int max_level = 3;
    int overruns_to_raise = 3;
    int slack_frames_to_lower = 20;
    double slack_fraction = 0.7;
};

template <class V>
void describe(V& v, LoadSheddingConfig& c) {
    v.field("enabled", c.enabled,
            config::Doc("lower the VO's load while frames overrun the budget, and restore it when there is slack"));
    v.field("max_level", c.max_level, config::Range<int>{1, 10},
            config::Doc("highest shedding level; level L of max M keeps max_features * (1 - L / (2 M)) features (down "
                        "to half at M)"));
    v.field("overruns_to_raise", c.overruns_to_raise, config::Range<int>{1, 1000},
            config::Doc("consecutive overruns that raise the level by one"));
    v.field("slack_frames_to_lower", c.slack_frames_to_lower, config::Range<int>{1, 10000},
            config::Doc("consecutive frames with slack that lower it by one"));
    v.field("slack_fraction", c.slack_fraction, config::Range<double>{0.05, 1.0},
            config::Doc("a frame has slack when its work took less than this share of the budget"));
}

/// The "loop" block; each key's meaning, unit and range are in describe() below.
struct LoopConfig {
    double budget_ms = 0;
    int threads = 0;
    LoadSheddingConfig load_shedding;
};

template <class V>
void describe(V& v, LoopConfig& c) {
    v.field("budget_ms", c.budget_ms, config::Range<double>{0.0, 10000.0},
            config::Doc("time allowed per frame; 0 takes it from the source's frame rate (1000 / fps: a dataset's "
                        "timestamps, a video's container, `capture.fps`)")
                .unit("ms"));
    v.field("threads", c.threads, config::Range<int>{0, 64},
            config::Doc("threads OpenCV's parallel loops in the VO may use (optical flow, detection, matching): 0 one "
                        "per core (OpenCV's default), 1 the VO loop's own thread only. On the rover, leave cores for "
                        "the navigation stack; `make bench` measures the gain per front-end (bench/results.md). "
                        "Applied at a SIGHUP reload too"));
    v.section("load_shedding", c.load_shedding);
}

struct LoopCounters {
    std::int64_t captured = 0;   ///< frames the loop saw at its source: processed + dropped (+ the one in work)
    std::int64_t processed = 0;  ///< frames whose work finished
    std::int64_t dropped = 0;    ///< frames skipped because a newer one had arrived when the loop was free
    std::int64_t overruns = 0;   ///< processed frames whose work took longer than the budget
};

class FrameBudget {
public:
    /// `camera_fps` is the source's nominal rate; it is needed (> 0) only when config.budget_ms is 0.
    static Result<FrameBudget> create(const LoopConfig& config, double camera_fps);

    double budget_ms() const { return static_cast<double>(budget_ns_) * 1e-6; }

    /// A new loop block (a config reload): the budget and the shedding bounds change, the counters stay. The level
    /// is clamped to the new max_level, and is 0 when shedding is now off. Fails as create() does.
    Status reconfigure(const LoopConfig& config);

    /// Frames from `first_sequence` on count as captured: the first take() after this counts the frames before its
    /// own as dropped instead of taking it as the origin. For a loop that knows where its source starts.
    void start_at(std::int64_t first_sequence);

    /// The loop takes frame `sequence` (the source's numbering, rising by one per frame). Returns how many frames it
    /// dropped since the last one it took; the first frame taken sets the origin, so frames before it are not counted.
    /// A sequence at or below the last one (a restarted source) sets a new origin.
    std::int64_t take(std::int64_t sequence);

    /// The work on the frame taken last ran from `started` to `finished`. Counts an overrun when it took longer than
    /// the budget and moves the load-shedding level. Returns true for an overrun.
    bool finish(Timestamp started, Timestamp finished);

    const LoopCounters& counters() const { return counters_; }
    const LoadSheddingConfig& load_shedding() const { return shedding_; }
    /// 0 = full quality; rises to config.load_shedding.max_level while frames overrun.
    int shedding_level() const { return shedding_level_; }

private:
    FrameBudget(LoadSheddingConfig shedding, std::int64_t budget_ns, double camera_fps)
        : shedding_(shedding), budget_ns_(budget_ns), camera_fps_(camera_fps) {}
    void update_shedding(bool overrun, std::int64_t took_ns);

    LoadSheddingConfig shedding_;
    std::int64_t budget_ns_;
    double camera_fps_;
    LoopCounters counters_;
    bool any_taken_ = false;
    std::int64_t last_sequence_ = 0;
    int shedding_level_ = 0;
    int overrun_streak_ = 0;
    int slack_streak_ = 0;
};

}  // namespace kuupvo::daemon
