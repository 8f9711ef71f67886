#include "daemon/frame_budget.hpp"

#include <algorithm>
#include <cmath>

#include "common/log.hpp"

namespace kuupvo::daemon {

namespace {
Result<std::int64_t> budget_ns_for(const LoopConfig& config, double camera_fps) {
    double budget_ms = config.budget_ms;
    if (budget_ms <= 0) {
        if (!(camera_fps > 0) || !std::isfinite(camera_fps)) {
            return make_error(log::str("loop.budget_ms is 0 (take it from the camera rate), but the frame source ",
                                       "reports no frame rate (", camera_fps, " fps): set loop.budget_ms"));
        }
        budget_ms = 1000.0 / camera_fps;
    }
    return static_cast<std::int64_t>(std::llround(budget_ms * 1e6));
}
}  // namespace

Result<FrameBudget> FrameBudget::create(const LoopConfig& config, double camera_fps) {
    auto budget_ns = budget_ns_for(config, camera_fps);
    if (!budget_ns) return budget_ns.error();
    return FrameBudget(config.load_shedding, *budget_ns, camera_fps);
}

Status FrameBudget::reconfigure(const LoopConfig& config) {
    auto budget_ns = budget_ns_for(config, camera_fps_);
    if (!budget_ns) return budget_ns.error();
    budget_ns_ = *budget_ns;
    shedding_ = config.load_shedding;
    shedding_level_ = shedding_.enabled ? std::min(shedding_level_, shedding_.max_level) : 0;
    overrun_streak_ = 0;
    slack_streak_ = 0;
    return {};
}

void FrameBudget::start_at(std::int64_t first_sequence) {
    any_taken_ = true;
    last_sequence_ = first_sequence - 1;
}

std::int64_t FrameBudget::take(std::int64_t sequence) {
    std::int64_t dropped = 0;
    if (any_taken_ && sequence > last_sequence_) dropped = sequence - last_sequence_ - 1;
    any_taken_ = true;
    last_sequence_ = sequence;
    counters_.dropped += dropped;
    counters_.captured += dropped + 1;
    return dropped;
}

bool FrameBudget::finish(Timestamp started, Timestamp finished) {
    const std::int64_t took_ns = finished.ns - started.ns;
    const bool overrun = took_ns > budget_ns_;
    ++counters_.processed;
    if (overrun) ++counters_.overruns;
    if (shedding_.enabled) update_shedding(overrun, took_ns);
    return overrun;
}

void FrameBudget::update_shedding(bool overrun, std::int64_t took_ns) {
    const bool slack = static_cast<double>(took_ns) < shedding_.slack_fraction * static_cast<double>(budget_ns_);
    overrun_streak_ = overrun ? overrun_streak_ + 1 : 0;
    slack_streak_ = slack ? slack_streak_ + 1 : 0;
    if (overrun_streak_ >= shedding_.overruns_to_raise && shedding_level_ < shedding_.max_level) {
        ++shedding_level_;
        overrun_streak_ = 0;
    } else if (slack_streak_ >= shedding_.slack_frames_to_lower && shedding_level_ > 0) {
        --shedding_level_;
        slack_streak_ = 0;
    }
}

}  // namespace kuupvo::daemon
