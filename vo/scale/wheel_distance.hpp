#pragma once
// The wheels' cumulative distance over time, as the daemon hands the readings in, read back at any time: linear
// between two readings, extrapolated at the latest rate a little past the newest one (a live reading arrives
// after the frame it belongs to).
//
// A reading is taken only when it is consistent with the newest one taken: newer, not going backwards (the
// distance is a path length) and within the top speed (vo.scale.wheels.max_speed_mps). A run of readings left
// out that are consistent among themselves (vo.scale.wheels.restart_after_readings) starts the history afresh
// from them, so one bad reading taken (a distance or a stamp far ahead) or a restarted encoder counter costs that
// run, not the rest of the drive; epoch() counts these restarts, and distances of different epochs are never
// compared. The first rejection of an episode and each restart are logged; an episode ends after a long run of
// readings taken.
#include <cstdint>
#include <deque>
#include <optional>
#include <string_view>
#include <vector>

#include "common/wheel_odometry.hpp"
#include "vo/scale/scale_config.hpp"

namespace kuupvo::vo {

/// What became of one reading.
enum class WheelReading { taken, not_finite, not_newer, backwards, too_fast, restarted };

std::string_view wheel_reading_name(WheelReading reading);

class WheelDistanceHistory {
public:
    explicit WheelDistanceHistory(const WheelScaleConfig& config) : config_(config) {}

    /// Takes the reading, or leaves it out and counts it (anything but taken and restarted).
    WheelReading add(const WheelOdometrySample& sample);
    /// The distance at `time` [m]; nullopt before the first reading, past the extrapolation limit, or when the
    /// readings around it were already forgotten.
    std::optional<double> distance_at(Timestamp time) const;
    /// Forgets readings older than `time`, keeping the last one before it for interpolation.
    void forget_before(Timestamp time);
    bool empty() const { return samples_.empty(); }
    /// Readings left out so far.
    std::uint64_t rejected() const { return rejected_; }
    /// Restarts of the history so far (see above).
    std::uint64_t epoch() const { return epoch_; }

private:
    WheelReading judge(const WheelOdometrySample& previous, const WheelOdometrySample& next) const;
    void note_rejected(WheelReading reading, const WheelOdometrySample& sample);

    WheelScaleConfig config_;
    std::deque<WheelOdometrySample> samples_;
    std::vector<WheelOdometrySample> restart_candidates_;  // the newest run of rejected, mutually consistent ones
    std::uint64_t rejected_ = 0;
    std::uint64_t rejected_in_episode_ = 0;
    int taken_since_rejection_ = 0;
    std::uint64_t epoch_ = 0;
};

}  // namespace kuupvo::vo
