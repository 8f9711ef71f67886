#include "vo/scale/slip_detector.hpp"

#include <algorithm>

namespace kuupvo::vo {

Timestamp SlipDetector::oldest_needed(Timestamp now) const {
    return Timestamp::from_ns(now.ns - static_cast<std::int64_t>(2e9 * config_.window_s));
}

void SlipDetector::restart() {
    history_.clear();
    estimate_ = SlipEstimate{};
}

const SlipEstimate& SlipDetector::update(Timestamp time, const Eigen::Vector3d& position_m,
                                         const WheelDistanceHistory& wheels) {
    history_.push_back(Sample{time, position_m});
    const Timestamp window_start = Timestamp::from_ns(time.ns - static_cast<std::int64_t>(1e9 * config_.window_s));
    // Keep one sample at or before the window's start: it is the start of the comparison.
    while (history_.size() > 2 && history_[1].time <= window_start) history_.pop_front();
    const bool was_slipping = estimate_.slipping;
    estimate_ = SlipEstimate{};
    const Sample& start = history_.front();
    // Less than most of a window of tracked frames (just started, or after a gap): nothing to compare yet.
    if (seconds_between(time, start.time) < 0.8 * config_.window_s) return estimate_;
    const auto wheel_start = wheels.distance_at(start.time);
    const auto wheel_end = wheels.distance_at(time);
    if (!wheel_start || !wheel_end) return estimate_;
    estimate_.wheel_distance_m = *wheel_end - *wheel_start;
    estimate_.visual_distance_m = (position_m - start.position_m).norm();
    if (estimate_.wheel_distance_m < config_.min_wheel_distance_m) return estimate_;
    estimate_.known = true;
    estimate_.ratio = std::clamp(1.0 - estimate_.visual_distance_m / estimate_.wheel_distance_m, 0.0, 1.0);
    estimate_.slipping = was_slipping ? estimate_.ratio >= config_.clear_ratio : estimate_.ratio > config_.detect_ratio;
    return estimate_;
}

}  // namespace kuupvo::vo
