#include <doctest/doctest.h>

#include "daemon/wheel_feed.hpp"
#include "test/support/data.hpp"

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
    vo::ScaleEstimator estimator{vo::ScaleConfig{}};
    CHECK_FALSE(estimator.has_wheel_data());
    (*feed)->feed_until(Timestamp::from_seconds(0.1), estimator);
    CHECK(estimator.has_wheel_data());
    // The reading at 0.2 s was not handed on yet: the same reading again would be refused as not newer.
    CHECK(estimator.add_wheel({Timestamp::from_seconds(0.2), 0.02}));
    CHECK_FALSE(estimator.add_wheel({Timestamp::from_seconds(0.2), 0.02}));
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
