// vo::WheelDistanceHistory's acceptance of readings: backwards, beyond the top speed, and the restart after a run
// of readings that contradict the newest one taken.
#include <doctest/doctest.h>

#include "vo/scale/wheel_distance.hpp"

using namespace kuupvo;

namespace {
WheelOdometrySample at(double t, double distance_m) { return {Timestamp::from_seconds(t), distance_m}; }
}  // namespace

TEST_CASE("wheel distance: a reading going backwards or beyond vo.scale.wheels.max_speed_mps is left out and counted") {
    vo::WheelScaleConfig config;
    config.max_speed_mps = 2;
    vo::WheelDistanceHistory wheels(config);
    REQUIRE(wheels.add(at(0.0, 10.0)) == vo::WheelReading::taken);
    CHECK(wheels.add(at(0.1, 9.99)) == vo::WheelReading::backwards);
    // 2 m/s over 0.2 s: 0.4 m at most.
    CHECK(wheels.add(at(0.2, 10.41)) == vo::WheelReading::too_fast);
    CHECK(wheels.add(at(0.2, 10.39)) == vo::WheelReading::taken);
    // Millimetres read as metres at 0.2 m/s: 20 m more in 0.1 s.
    CHECK(wheels.add(at(0.3, 10.39 + 20)) == vo::WheelReading::too_fast);
    CHECK(wheels.add(at(0.3, 10.39)) == vo::WheelReading::taken);  // standing still is fine
    CHECK(wheels.rejected() == 3);
    CHECK(wheels.epoch() == 0);
    CHECK(*wheels.distance_at(Timestamp::from_seconds(0.1)) == doctest::Approx(10.195));
}

TEST_CASE(
    "wheel distance: vo.scale.wheels.restart_after_readings consistent readings left out start the history "
    "afresh (a restarted counter); inconsistent ones never do") {
    vo::WheelScaleConfig config;
    config.restart_after_readings = 4;
    vo::WheelDistanceHistory wheels(config);
    for (int k = 0; k < 5; ++k) REQUIRE(wheels.add(at(0.1 * k, 100 + 0.02 * k)) == vo::WheelReading::taken);
    // The encoder counter restarts at 0 and counts on at 0.2 m/s.
    CHECK(wheels.add(at(0.5, 0.00)) == vo::WheelReading::backwards);
    CHECK(wheels.add(at(0.6, 0.02)) == vo::WheelReading::backwards);
    CHECK(wheels.add(at(0.7, 0.04)) == vo::WheelReading::backwards);
    CHECK(wheels.add(at(0.8, 0.06)) == vo::WheelReading::restarted);
    CHECK(wheels.epoch() == 1);
    CHECK(wheels.rejected() == 3);
    CHECK(wheels.add(at(0.9, 0.08)) == vo::WheelReading::taken);
    CHECK(*wheels.distance_at(Timestamp::from_seconds(0.55)) == doctest::Approx(0.01));
    // Before the restart's first reading the distances of the old counter are gone.
    CHECK_FALSE(wheels.distance_at(Timestamp::from_seconds(0.45)));

    // d and -d interleaved: the -d ones go backwards among themselves too, so they never restart the history.
    vo::WheelDistanceHistory interleaved(config);
    int restarts = 0;
    for (int k = 0; k < 100; ++k) {
        const double d = 0.02 * k;
        if (interleaved.add(at(0.1 * k, k % 2 == 1 ? -d : d)) == vo::WheelReading::restarted) ++restarts;
    }
    CHECK(restarts == 0);
    CHECK(interleaved.rejected() == 50);
    CHECK(*interleaved.distance_at(Timestamp::from_seconds(9.8)) == doctest::Approx(1.96));
}
