#pragma once
// Wheel slip: over the last vo.scale.slip.window_s, the distance the camera moved by vision (in metres, at the
// estimated scale) against the distance the wheels report. The slip ratio is 1 - vision / wheels, clamped to
// [0, 1]: 0 when the rover moved as far as its wheels turned, 1 when it did not move at all. An episode starts
// above detect_ratio and ends below clear_ratio, so noise around one threshold does not flicker.
#include <deque>

#include <Eigen/Core>

#include "common/timestamp.hpp"
#include "vo/scale/scale_config.hpp"
#include "vo/scale/wheel_distance.hpp"

namespace kuupvo::vo {

struct SlipEstimate {
    bool known = false;            ///< enough wheel travel over the window to compare (not in an in-place turn)
    double ratio = 0;              ///< 1 - visual / wheel distance, in [0, 1]; 0 while unknown
    bool slipping = false;         ///< inside a slip episode
    double wheel_distance_m = 0;   ///< over the window [m]
    double visual_distance_m = 0;  ///< straight-line camera motion over the window [m]
};

class SlipDetector {
public:
    explicit SlipDetector(const SlipConfig& config) : config_(config) {}

    /// A tracked frame at `time` with the camera at `position_m` (metric). Returns the estimate for that frame.
    const SlipEstimate& update(Timestamp time, const Eigen::Vector3d& position_m, const WheelDistanceHistory& wheels);
    /// The frames so far came from another map (a firewall reset): compare only frames from now on.
    void restart();
    const SlipEstimate& estimate() const { return estimate_; }
    /// Oldest time the detector still needs wheel readings for.
    Timestamp oldest_needed(Timestamp now) const;

private:
    struct Sample {
        Timestamp time;
        Eigen::Vector3d position_m;
    };
    SlipConfig config_;
    std::deque<Sample> history_;
    SlipEstimate estimate_;
};

}  // namespace kuupvo::vo
