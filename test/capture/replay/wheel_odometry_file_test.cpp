#include <doctest/doctest.h>

#include "capture/replay/wheel_odometry_file.hpp"
#include "test/support/data.hpp"

using namespace kuupvo;

TEST_CASE("wheel odometry file: readings with comments and commas; found only in a dataset folder that has it") {
    test::TempDir dir;
    CHECK_FALSE(capture::find_wheel_odometry(dir.path()));
    test::write_file(dir.file("wheel_odometry.txt"), "# t [s] distance [m]\n0.0 0.0\n\n0.05, 0.0101\n0.1\t0.02\n");
    const auto file = capture::find_wheel_odometry(dir.path());
    REQUIRE(file);
    auto samples = capture::read_wheel_odometry_file(*file);
    REQUIRE_MESSAGE(samples.ok(), samples.message());
    REQUIRE(samples->size() == 3);
    CHECK((*samples)[1].time == Timestamp::from_seconds(0.05));
    CHECK((*samples)[2].distance_m == doctest::Approx(0.02));
}

TEST_CASE("wheel odometry file: a bad line, a time going back or an empty file is an error naming file and line") {
    test::TempDir dir;
    const std::string file = dir.file("wheel_odometry.txt");
    test::write_file(file, "0.0 0.0\n0.1 x\n");
    auto bad = capture::read_wheel_odometry_file(file);
    REQUIRE_FALSE(bad.ok());
    CHECK(bad.message().find("wheel_odometry.txt:2") != std::string::npos);
    test::write_file(file, "0.0 0.0\n0.1 0.01 7\n");
    CHECK_FALSE(capture::read_wheel_odometry_file(file).ok());
    test::write_file(file, "0.2 0.0\n0.1 0.01\n");
    auto back = capture::read_wheel_odometry_file(file);
    REQUIRE_FALSE(back.ok());
    CHECK(back.message().find("does not increase") != std::string::npos);
    test::write_file(file, "# nothing\n");
    auto empty = capture::read_wheel_odometry_file(file);
    REQUIRE_FALSE(empty.ok());
    CHECK(empty.message().find("no wheel-odometry readings") != std::string::npos);
}
