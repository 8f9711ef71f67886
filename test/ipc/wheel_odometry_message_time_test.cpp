// Found by the lcm_messages fuzz target (make fuzz): a wheel message's utime times 1000 overflowed.
#include <doctest/doctest.h>

#include <limits>

#include "ipc/lcm_subscriber/wheel_odometry_subscriber.hpp"

using kuupvo::ipc::wheel_sample_from;

TEST_CASE("wheel odometry message: a utime that nanoseconds cannot hold is no reading, never an overflow") {
    kuupvo::wheel_odometry_t message{};
    message.quality = kuupvo::wheel_odometry_t::QUALITY_GOOD;
    message.distance_valid = true;
    message.distance_m = 1.5;
    constexpr std::int64_t kLargest = std::numeric_limits<std::int64_t>::max() / 1000;
    message.utime = kLargest;  // 2262-04-11: still a time
    const auto latest = wheel_sample_from(message, std::nullopt);
    REQUIRE(latest);
    CHECK(latest->time.ns == kLargest * 1000);
    for (const std::int64_t utime :
         {kLargest + 1, std::int64_t{14073748836532800}, std::int64_t{-1}, std::numeric_limits<std::int64_t>::min()}) {
        CAPTURE(utime);
        message.utime = utime;
        CHECK_FALSE(wheel_sample_from(message, std::nullopt));
        message.distance_valid = false;  // and speed-only: the time difference to the last reading
        message.velocity_valid = true;
        message.forward_velocity_mps = 1.0;
        CHECK_FALSE(wheel_sample_from(message, latest));
        message.distance_valid = true;
        message.velocity_valid = false;
    }
}
