#include <doctest/doctest.h>

#include "daemon/wheel_feed.hpp"
#include "test/support/data.hpp"
#include "test/support/test_cameras.hpp"

using namespace kuupvo;
using daemon::WheelFeed;
using daemon::WheelOdometryConfig;
using daemon::WheelOdometrySource;

TEST_CASE("wheel feed: auto reads the dataset's file in replay and feeds readings up to each frame's time") {
    test::TempDir dir;
    test::write_file(dir.file("wheel_odometry.txt"), "0.0 0.0\n0.1 0.01\n0.2 0.02\n");
    auto feed = WheelFeed::open(WheelOdometryConfig{}, dir.path(), nullptr, "WHEEL_ODOMETRY");
    REQUIRE_MESSAGE(feed.ok(), feed.message());
    REQUIRE(*feed);
    auto pipeline = vo::Pipeline::create(test::imx219_like_fisheye(), vo::PipelineConfig{}, monotonic_clock());
    REQUIRE_MESSAGE(pipeline.ok(), pipeline.message());
    std::vector<WheelOdometrySample> readings;
    (*feed)->take_until(Timestamp::from_seconds(0.1), readings);
    REQUIRE(readings.size() == 2);
    CHECK(readings[1].distance_m == 0.01);
    for (const auto& reading : readings) CHECK((*pipeline)->add_wheel(reading));
    // The readings up to 0.1 s reached the scale stage (an older one is now refused); the one at 0.2 s was not
    // handed on yet: it is taken once, and the same reading again is refused as not newer.
    CHECK_FALSE((*pipeline)->add_wheel({Timestamp::from_seconds(0.05), 0.005}));
    CHECK((*pipeline)->add_wheel({Timestamp::from_seconds(0.2), 0.02}));
    CHECK_FALSE((*pipeline)->add_wheel({Timestamp::from_seconds(0.2), 0.02}));
}

TEST_CASE("wheel feed: none, a dataset without the file, a bad file and LCM without LCM") {
    test::TempDir dir;
    auto automatic = WheelFeed::open(WheelOdometryConfig{}, dir.path(), nullptr, "W");
    REQUIRE(automatic.ok());
    CHECK_FALSE(*automatic);  // a replay without wheel data: the camera height alone

    WheelOdometryConfig dataset{WheelOdometrySource::dataset};
    auto missing = WheelFeed::open(dataset, dir.path(), nullptr, "W");
    REQUIRE_FALSE(missing.ok());
    CHECK(missing.message().find("has no wheel_odometry.txt") != std::string::npos);
    test::write_file(dir.file("wheel_odometry.txt"), "0.0 zero\n");
    auto bad = WheelFeed::open(dataset, dir.path(), nullptr, "W");
    REQUIRE_FALSE(bad.ok());
    CHECK(bad.message().find("wheel_odometry.txt:1") != std::string::npos);

    auto no_lcm = WheelFeed::open(WheelOdometryConfig{WheelOdometrySource::lcm}, dir.path(), nullptr, "W");
    REQUIRE_FALSE(no_lcm.ok());
    CHECK(no_lcm.message().find("lcm.enabled is false") != std::string::npos);
    auto none = WheelFeed::open(WheelOdometryConfig{WheelOdometrySource::none}, dir.path(), nullptr, "W");
    REQUIRE(none.ok());
    CHECK_FALSE(*none);
}
