#include "vo/scale/wheel_distance.hpp"

#include <algorithm>
#include <cmath>

namespace kuupvo::vo {

bool WheelDistanceHistory::add(const WheelOdometrySample& sample) {
    if (!std::isfinite(sample.distance_m) || (!samples_.empty() && sample.time <= samples_.back().time)) {
        ++rejected_;
        return false;
    }
    samples_.push_back(sample);
    return true;
}

std::optional<double> WheelDistanceHistory::distance_at(Timestamp time) const {
    if (samples_.empty() || time < samples_.front().time) return std::nullopt;
    const auto linear = [time](const WheelOdometrySample& a, const WheelOdometrySample& b) {
        const double span = seconds_between(b.time, a.time);
        return a.distance_m + (b.distance_m - a.distance_m) * seconds_between(time, a.time) / span;
    };
    const WheelOdometrySample& newest = samples_.back();
    if (time >= newest.time) {
        if (seconds_between(time, newest.time) > max_extrapolation_s_) return std::nullopt;
        if (samples_.size() < 2 || time == newest.time) return newest.distance_m;
        return linear(samples_[samples_.size() - 2], newest);
    }
    const auto after = std::upper_bound(samples_.begin(), samples_.end(), time,
                                        [](Timestamp t, const WheelOdometrySample& s) { return t < s.time; });
    return linear(*std::prev(after), *after);
}

void WheelDistanceHistory::forget_before(Timestamp time) {
    while (samples_.size() > 2 && samples_[1].time <= time) samples_.pop_front();
}

}  // namespace kuupvo::vo
