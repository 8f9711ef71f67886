#include <doctest/doctest.h>

#include <cmath>

#include "tools/synth/drive.hpp"

using namespace kuupvo::synth;

namespace {
constexpr double kPi = 3.14159265358979323846;
}

TEST_CASE("synth trajectory: the square drives its sides and turns 90 degrees on the spot") {
    TrajectoryParams p;
    p.type = TrajectoryType::square;
    p.side_m = 1.0;
    p.speed_mps = 0.25;      // 4 s a side
    p.turn_rate_deg_s = 30;  // 3 s a turn
    auto t = Drive::plan(p, 30, 1);
    REQUIRE(t.ok());
    const PlanarState after_side = t->state(4.0);
    CHECK(after_side.x == doctest::Approx(1.0));
    CHECK(after_side.y == doctest::Approx(0.0));
    const PlanarState mid_turn = t->state(5.5);
    CHECK(mid_turn.x == doctest::Approx(1.0));  // turning in place
    CHECK(mid_turn.yaw == doctest::Approx(kPi / 4));
    const PlanarState second_corner = t->state(11.0);
    CHECK(second_corner.x == doctest::Approx(1.0));
    CHECK(second_corner.y == doctest::Approx(1.0));
    CHECK(second_corner.distance == doctest::Approx(2.0));
    const PlanarState back = t->state(28.0);  // four sides and four turns
    CHECK(back.x == doctest::Approx(0.0).epsilon(1e-9));
    CHECK(back.y == doctest::Approx(0.0).epsilon(1e-9));
    CHECK(std::remainder(back.yaw, 2 * kPi) == doctest::Approx(0.0));
}

TEST_CASE("synth trajectory: tank turns stay on the spot, figure 8 returns to its start") {
    TrajectoryParams p;
    p.type = TrajectoryType::tank_turn;
    auto turn = Drive::plan(p, 10, 1);
    REQUIRE(turn.ok());
    CHECK(turn->state(7).x == 0.0);
    CHECK(turn->state(7).distance == 0.0);
    CHECK(turn->state(7).yaw == doctest::Approx(7 * p.turn_rate_deg_s * kPi / 180));

    p.type = TrajectoryType::figure8;
    p.radius_m = 1.0;
    p.speed_mps = 0.2;
    const double loop_s = 2 * kPi * p.radius_m / p.speed_mps;
    auto eight = Drive::plan(p, 2 * loop_s + 1, 1);
    REQUIRE(eight.ok());
    CHECK(eight->state(loop_s).x == doctest::Approx(0.0).epsilon(1e-9));
    CHECK(eight->state(0.5 * loop_s).y == doctest::Approx(2.0));   // top of the left loop
    CHECK(eight->state(1.5 * loop_s).y == doctest::Approx(-2.0));  // bottom of the right loop
}

TEST_CASE("synth trajectory: the random drive is reproducible and differs between seeds") {
    TrajectoryParams p;
    p.type = TrajectoryType::random;
    auto a = Drive::plan(p, 120, 7), b = Drive::plan(p, 120, 7), c = Drive::plan(p, 120, 8);
    REQUIRE(a.ok());
    CHECK(a->state(100).x == b->state(100).x);
    CHECK(a->state(100).yaw == b->state(100).yaw);
    CHECK(a->state(100).x != c->state(100).x);
    CHECK(a->max_radius() < 12.0);  // it turns back towards the start beyond 8 m
}

TEST_CASE("synth trajectory: a zero-length drive still has its start pose") {
    for (const auto& entry : kTrajectoryTypeNames) {
        TrajectoryParams p;
        p.type = entry.value;
        auto t = Drive::plan(p, 0.0, 1);
        REQUIRE(t.ok());
        CHECK(t->state(0).x == 0.0);
        CHECK(t->state(0).yaw == 0.0);
    }
}
