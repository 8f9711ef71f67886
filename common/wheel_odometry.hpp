#pragma once
// One wheel-odometry reading as every layer passes it on: the replay reader (capture/replay/wheel_odometry_file),
// the LCM subscriber (ipc/lcm_subscriber/wheel_odometry_subscriber) and the scale estimator (vo/scale/) that the
// daemon feeds with it.
#include "common/timestamp.hpp"

namespace kuupvo {

struct WheelOdometrySample {
    Timestamp time;         ///< when the encoders were read, on the frames' clock (CLOCK_MONOTONIC live,
                            ///< the dataset's clock in replay)
    double distance_m = 0;  ///< cumulative path length of the rover's centre since the encoders started [m]:
                            ///< the mean of the left and right wheels, so an in-place turn adds nothing
};

}  // namespace kuupvo
