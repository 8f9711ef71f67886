#include "vo/scale/wheel_distance.hpp"

#include <algorithm>
#include <cmath>

#include "common/log.hpp"

namespace kuupvo::vo {

namespace {
constexpr const char* kLog = "scale";
/// Readings taken in a row that end an episode of rejections: at the usual 10-50 Hz, a few seconds.
constexpr int kReadingsEndingEpisode = 100;
}  // namespace

std::string_view wheel_reading_name(WheelReading reading) {
    switch (reading) {
        case WheelReading::taken: return "taken";
        case WheelReading::not_finite: return "not finite";
        case WheelReading::not_newer: return "not newer than the last";
        case WheelReading::backwards: return "going backwards";
        case WheelReading::too_fast: return "faster than vo.scale.wheels.max_speed_mps";
        case WheelReading::restarted: return "restarted the history";
    }
    return "unknown";
}

WheelReading WheelDistanceHistory::judge(const WheelOdometrySample& previous, const WheelOdometrySample& next) const {
    if (next.time <= previous.time) return WheelReading::not_newer;
    if (next.distance_m < previous.distance_m) return WheelReading::backwards;
    if (next.distance_m - previous.distance_m > config_.max_speed_mps * seconds_between(next.time, previous.time))
        return WheelReading::too_fast;
    return WheelReading::taken;
}

WheelReading WheelDistanceHistory::add(const WheelOdometrySample& sample) {
    if (!std::isfinite(sample.distance_m)) {
        note_rejected(WheelReading::not_finite, sample);
        return WheelReading::not_finite;
    }
    const WheelReading verdict = samples_.empty() ? WheelReading::taken : judge(samples_.back(), sample);
    if (verdict == WheelReading::taken) {
        samples_.push_back(sample);
        restart_candidates_.clear();
        if (rejected_in_episode_ > 0 && ++taken_since_rejection_ >= kReadingsEndingEpisode) {
            log::info(kLog, log::str("wheel readings taken again: ", rejected_in_episode_, " left out before"));
            rejected_in_episode_ = 0;
        }
        return verdict;
    }
    if (!restart_candidates_.empty() && judge(restart_candidates_.back(), sample) != WheelReading::taken)
        restart_candidates_.clear();
    restart_candidates_.push_back(sample);
    if (restart_candidates_.size() < static_cast<std::size_t>(config_.restart_after_readings)) {
        note_rejected(verdict, sample);
        return verdict;
    }
    log::warn(kLog, log::str("wheel history restarted at ", restart_candidates_.front().distance_m, " m (",
                             restart_candidates_.front().time.seconds(), " s) after ", restart_candidates_.size(),
                             " consistent readings left out; the newest taken before was ", samples_.back().distance_m,
                             " m (", samples_.back().time.seconds(), " s)"));
    samples_.assign(restart_candidates_.begin(), restart_candidates_.end());
    restart_candidates_.clear();
    ++epoch_;
    return WheelReading::restarted;
}

void WheelDistanceHistory::note_rejected(WheelReading reading, const WheelOdometrySample& sample) {
    ++rejected_;
    taken_since_rejection_ = 0;
    if (rejected_in_episode_++ > 0) return;
    std::string newest = samples_.empty()
                             ? std::string("none")
                             : log::str(samples_.back().distance_m, " m at ", samples_.back().time.seconds(), " s");
    log::warn(kLog, log::str("wheel reading left out (", wheel_reading_name(reading), "): ", sample.distance_m,
                             " m at ", sample.time.seconds(), " s; the newest taken: ", newest,
                             " (further ones are counted in VO_STATUS wheel_readings_rejected)"));
}

std::optional<double> WheelDistanceHistory::distance_at(Timestamp time) const {
    if (samples_.empty() || time < samples_.front().time) return std::nullopt;
    const auto linear = [time](const WheelOdometrySample& a, const WheelOdometrySample& b) {
        const double span = seconds_between(b.time, a.time);
        return a.distance_m + (b.distance_m - a.distance_m) * seconds_between(time, a.time) / span;
    };
    const WheelOdometrySample& newest = samples_.back();
    if (time >= newest.time) {
        if (seconds_between(time, newest.time) > config_.max_extrapolation_s) return std::nullopt;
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
