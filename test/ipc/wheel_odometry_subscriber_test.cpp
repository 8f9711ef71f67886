#include <doctest/doctest.h>

#include <limits>

#include "ipc/lcm_publisher/lcm_publisher.hpp"
#include "ipc/lcm_subscriber/wheel_odometry_subscriber.hpp"

using kuupvo::Timestamp;
using kuupvo::WheelOdometrySample;
using kuupvo::ipc::wheel_sample_from;

namespace {
kuupvo::wheel_odometry_t message_at(double seconds) {
    kuupvo::wheel_odometry_t message{};
    message.utime = static_cast<std::int64_t>(seconds * 1e6);
    message.quality = kuupvo::wheel_odometry_t::QUALITY_GOOD;
    return message;
}
}  // namespace

TEST_CASE("wheel odometry message: the distance when valid, else the speed integrated, invalid ones left out") {
    auto with_distance = message_at(2.0);
    with_distance.distance_valid = true;
    with_distance.distance_m = 1.25;
    const auto a = wheel_sample_from(with_distance, std::nullopt);
    REQUIRE(a);
    CHECK(a->time == Timestamp::from_seconds(2.0));
    CHECK(a->distance_m == 1.25);

    auto reversing = message_at(2.5);
    reversing.velocity_valid = true;
    reversing.forward_velocity_mps = -0.2;  // path length: reversing counts as travel
    const auto b = wheel_sample_from(reversing, a);
    REQUIRE(b);
    CHECK(b->distance_m == doctest::Approx(1.35));
    CHECK(wheel_sample_from(reversing, std::nullopt)->distance_m == 0.0);

    auto invalid = with_distance;
    invalid.quality = kuupvo::wheel_odometry_t::QUALITY_INVALID;
    CHECK_FALSE(wheel_sample_from(invalid, a));
    CHECK_FALSE(wheel_sample_from(message_at(3.0), a));  // nothing valid in it
    auto degraded = with_distance;
    degraded.quality = kuupvo::wheel_odometry_t::QUALITY_DEGRADED;
    CHECK(wheel_sample_from(degraded, std::nullopt));
}

TEST_CASE("wheel odometry subscriber: readings published on the channel arrive in order; others are counted") {
    kuupvo::ipc::LcmConfig config;
    config.url = "memq://";
    auto publisher = kuupvo::ipc::LcmPublisher::create(config);
    REQUIRE_MESSAGE(publisher.ok(), publisher.message());
    lcm::LCM& lcm = (*publisher)->connection();
    kuupvo::ipc::WheelOdometrySubscriber subscriber(lcm, config.channels.wheel_odometry, 1.0);
    for (int i = 0; i < 3; ++i) {
        auto message = message_at(1.0 + 0.1 * i);
        message.distance_valid = true;
        message.distance_m = 0.02 * i;
        REQUIRE(lcm.publish(config.channels.wheel_odometry, &message) == 0);
    }
    auto invalid = message_at(1.5);
    invalid.quality = kuupvo::wheel_odometry_t::QUALITY_INVALID;
    REQUIRE(lcm.publish(config.channels.wheel_odometry, &invalid) == 0);
    subscriber.poll(Timestamp::from_seconds(1.2));
    const std::vector<WheelOdometrySample> samples = subscriber.take();
    REQUIRE(samples.size() == 3);
    CHECK(samples[2].distance_m == doctest::Approx(0.04));
    CHECK(samples[1].time == Timestamp::from_seconds(1.1));
    CHECK(subscriber.received() == 4);
    CHECK(subscriber.unusable() == 1);
    CHECK(subscriber.take().empty());
}

TEST_CASE(
    "wheel odometry subscriber: a message stamped 31 years ahead is left out and counted, and the readings after "
    "it are taken, velocity-only ones integrated from the last one taken") {
    kuupvo::ipc::LcmConfig config;
    config.url = "memq://";
    auto publisher = kuupvo::ipc::LcmPublisher::create(config);
    REQUIRE_MESSAGE(publisher.ok(), publisher.message());
    lcm::LCM& lcm = (*publisher)->connection();
    kuupvo::ipc::WheelOdometrySubscriber subscriber(lcm, config.channels.wheel_odometry, 1.0);
    const auto publish_velocity = [&](double seconds) {
        auto message = message_at(seconds);
        message.velocity_valid = true;
        message.forward_velocity_mps = 0.2;
        REQUIRE(lcm.publish(config.channels.wheel_odometry, &message) == 0);
    };
    publish_velocity(100.0);
    publish_velocity(100.0 + 31 * 365.25 * 86400);
    publish_velocity(100.5);
    publish_velocity(101.0);
    // Within wheel_odometry.max_ahead_s of the frame: a reading that arrived just after it.
    publish_velocity(101.9);
    subscriber.poll(Timestamp::from_seconds(101.0));
    const std::vector<WheelOdometrySample> samples = subscriber.take();
    REQUIRE(samples.size() == 4);
    CHECK(samples[1].distance_m == doctest::Approx(0.1));
    CHECK(samples[3].distance_m == doctest::Approx(0.38));
    CHECK(subscriber.from_future() == 1);
    CHECK(subscriber.unusable() == 0);
}

TEST_CASE("wheel odometry message: a utime below 0 or beyond what a Timestamp holds in ns is left out") {
    auto message = message_at(0);
    message.distance_valid = true;
    message.utime = -1;
    CHECK_FALSE(wheel_sample_from(message, std::nullopt));
    message.utime = std::numeric_limits<std::int64_t>::max();
    CHECK_FALSE(wheel_sample_from(message, std::nullopt));
    message.utime = std::numeric_limits<std::int64_t>::max() / 1000;
    CHECK(wheel_sample_from(message, std::nullopt));
}
