#pragma once
// The wheels' cumulative distance over time, as the daemon hands the readings in, read back at any time: linear
// between two readings, extrapolated at the latest rate a little past the newest one (a live reading arrives
// after the frame it belongs to).
#include <cstdint>
#include <deque>
#include <optional>

#include "common/wheel_odometry.hpp"

namespace kuupvo::vo {

class WheelDistanceHistory {
public:
    /// `max_extrapolation_s`: how far past the newest reading distance_at() still answers.
    explicit WheelDistanceHistory(double max_extrapolation_s) : max_extrapolation_s_(max_extrapolation_s) {}

    /// False (and the sample is left out) when it is not newer than the last one or its distance is not finite.
    bool add(const WheelOdometrySample& sample);
    /// The distance at `time` [m]; nullopt before the first reading, past the extrapolation limit, or when the
    /// readings around it were already forgotten.
    std::optional<double> distance_at(Timestamp time) const;
    /// Forgets readings older than `time`, keeping the last one before it for interpolation.
    void forget_before(Timestamp time);
    bool empty() const { return samples_.empty(); }
    std::uint64_t rejected() const { return rejected_; }

private:
    double max_extrapolation_s_;
    std::deque<WheelOdometrySample> samples_;
    std::uint64_t rejected_ = 0;
};

}  // namespace kuupvo::vo
