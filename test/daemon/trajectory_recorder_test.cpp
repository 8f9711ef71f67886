#include <doctest/doctest.h>

#include <filesystem>

#include "common/trajectory/trajectory_io.hpp"
#include "daemon/trajectory_recorder.hpp"
#include "test/support/child_process.hpp"
#include "test/support/data.hpp"

using kuupvo::Pose;
using kuupvo::daemon::TrajectoryRecorder;

namespace {
kuupvo::vo::Odometry frame(std::uint64_t sequence, bool has_pose) {
    kuupvo::vo::Odometry o;
    o.sequence = sequence;
    o.capture_time = kuupvo::Timestamp::from_seconds(0.1 * static_cast<double>(sequence));
    o.has_pose = has_pose;
    o.state = has_pose ? kuupvo::vo::TrackingState::tracking : kuupvo::vo::TrackingState::initialising;
    o.T_w_c = Pose(Eigen::Quaterniond::Identity(), Eigen::Vector3d(static_cast<double>(sequence), 0, 0));
    return o;
}
}  // namespace

TEST_CASE("trajectory recorder: KITTI lines pair with the source's frames although frames were dropped") {
    TrajectoryRecorder recorder;
    recorder.add(frame(0, false));  // initialising: the identity
    recorder.add(frame(2, true));   // frame 1 was dropped
    recorder.add(frame(5, true));   // frames 3 and 4 were dropped
    CHECK(recorder.frames() == 6);
    CHECK(recorder.frames_with_pose() == 2);

    kuupvo::test::TempDir dir;
    REQUIRE(recorder.write(dir.file("t.kitti"), kuupvo::TrajectoryFormat::kitti).ok());
    auto kitti = kuupvo::read_kitti(dir.file("t.kitti"), "");
    REQUIRE_MESSAGE(kitti.ok(), kitti.message());
    REQUIRE(kitti->size() == 6);
    const std::vector<double> x{0, 0, 2, 2, 2, 5};
    for (std::size_t i = 0; i < 6; ++i) CHECK(kitti->poses[i].translation().x() == x[i]);

    REQUIRE(recorder.write(dir.file("t.tum"), kuupvo::TrajectoryFormat::tum).ok());
    auto tum = kuupvo::read_trajectory(dir.file("t.tum"), kuupvo::TrajectoryFormat::tum);
    REQUIRE(tum.ok());
    REQUIRE(tum->size() == 2);
    CHECK(tum->stamps[1].seconds() == doctest::Approx(0.5));
}

TEST_CASE(
    "trajectory recorder: streamed as frames are added, the file is at every frame what write() gives, in each "
    "format; an older file is replaced at once; a stream that got no pose leaves no file") {
    kuupvo::test::TempDir dir;
    for (const kuupvo::TrajectoryFormat format :
         {kuupvo::TrajectoryFormat::tum, kuupvo::TrajectoryFormat::kitti, kuupvo::TrajectoryFormat::euroc}) {
        const std::string streamed = dir.file("streamed"), written = dir.file("written");
        kuupvo::test::write_file(streamed, "an older run's trajectory\n");
        TrajectoryRecorder recorder;
        REQUIRE(recorder.stream_to(streamed, format).ok());
        CHECK(kuupvo::test::read_text(streamed).find("older") == std::string::npos);
        for (const std::uint64_t sequence : {0, 1, 3, 4}) {
            recorder.add(frame(sequence, sequence > 0));
            if (recorder.lines(format) == 0) continue;  // write() refuses an empty trajectory
            REQUIRE(recorder.write(written, format).ok());
            CHECK(kuupvo::test::read_text(streamed) == kuupvo::test::read_text(written));
        }
        auto read = kuupvo::read_trajectory(streamed, format);
        REQUIRE_MESSAGE(read.ok(), read.message());
        CHECK(read->size() == (format == kuupvo::TrajectoryFormat::kitti ? 5 : 3));
        CHECK(recorder.finish_stream().ok());
        CHECK(std::filesystem::exists(streamed));
    }
    const std::string none = dir.file("none.tum");
    kuupvo::test::write_file(none, "an older run's trajectory\n");
    TrajectoryRecorder recorder;
    REQUIRE(recorder.stream_to(none, kuupvo::TrajectoryFormat::tum).ok());
    recorder.add(frame(0, false));
    CHECK(recorder.finish_stream().ok());
    CHECK_FALSE(std::filesystem::exists(none));
    CHECK_FALSE(recorder.stream_to(dir.file("no-such-folder/t.tum"), kuupvo::TrajectoryFormat::tum).ok());
}
