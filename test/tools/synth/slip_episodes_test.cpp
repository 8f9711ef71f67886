#include <doctest/doctest.h>

#include "tools/synth/sequence.hpp"

using namespace kuupvo;

TEST_CASE("synth: slip episodes take a tenth of the drive, while driving, and the wheels report twice the motion") {
    synth::SynthParams params;
    params.frames = 1200;
    params.terrain.size_m = 24;
    params.wheel_odometry.slip_sigma = 0;
    params.wheel_odometry.scale_bias = 0;
    auto sequence = synth::Sequence::create(params);
    REQUIRE_MESSAGE(sequence.ok(), sequence.message());
    const synth::Sequence& seq = **sequence;
    const auto& episodes = seq.slip_episodes();
    const double duration = seq.time(seq.frames() - 1);
    double in_slip = 0;
    for (const auto& e : episodes) {
        in_slip += e.end_s - e.start_s;
        CHECK(e.start_s >= 0.1 * duration);
        CHECK(e.ratio == 0.5);
    }
    CHECK(in_slip == doctest::Approx(0.1 * duration).epsilon(0.25));
    for (std::size_t i = 1; i < episodes.size(); ++i) CHECK(episodes[i].start_s >= episodes[i - 1].end_s);

    // Wheel travel against true camera travel over each episode: twice as far (ratio 0.5), and as far outside.
    const std::vector<double> wheels = seq.wheel_odometry();
    const auto frame_at = [&](double t) { return static_cast<std::size_t>(std::lround(t * params.fps)); };
    for (const auto& e : episodes) {
        const std::size_t a = frame_at(e.start_s) + 1, b = frame_at(e.end_s) - 1;
        const double wheel = wheels[b] - wheels[a];
        const double moved = (seq.camera_pose(seq.time(static_cast<int>(b))).translation() -
                              seq.camera_pose(seq.time(static_cast<int>(a))).translation())
                                 .norm();
        REQUIRE(moved > 0.1);  // driving, not turning
        CHECK(wheel / moved == doctest::Approx(2.0).epsilon(0.05));
    }
    CHECK(wheels.back() > 0);
}
