#include <doctest/doctest.h>

#include <string>

#include "common/trajectory/trajectory_io.hpp"
#include "test/support/data.hpp"

using namespace kuupvo;

namespace {

Trajectory sample_trajectory() {
    Trajectory trajectory;
    for (int i = 0; i < 5; ++i) {
        const Eigen::Quaterniond q(Eigen::AngleAxisd(0.3 * i, Eigen::Vector3d(0.2, 1.0, -0.1).normalized()));
        trajectory.poses.emplace_back(q, Eigen::Vector3d(1.5 * i, -0.25 * i * i, 1e5 + 0.125 * i));
        trajectory.stamps.push_back(Timestamp::from_ns(1403715273262142976LL + 50000000LL * i));
    }
    return trajectory;
}

/// `tolerance`: metres and radians.
void check_same(const Trajectory& a, const Trajectory& b, bool compare_stamps, double tolerance = 1e-9) {
    REQUIRE(a.size() == b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
        CHECK((a.poses[i].translation() - b.poses[i].translation()).norm() < tolerance);
        CHECK((a.poses[i].inverse() * b.poses[i]).rotation_angle() < tolerance);
        if (compare_stamps) CHECK(a.stamps[i] == b.stamps[i]);
    }
}

std::string error_of(const Result<Trajectory>& result) { return result.ok() ? "" : result.message(); }

}  // namespace

TEST_CASE("trajectory io: TUM, KITTI and EuRoC files read back what was written") {
    const test::TempDir dir;
    const Trajectory original = sample_trajectory();

    REQUIRE(write_tum(dir.file("t.tum"), original).ok());
    auto tum = read_tum(dir.file("t.tum"));
    REQUIRE(tum.ok());
    check_same(original, *tum, true);

    REQUIRE(write_euroc_csv(dir.file("e.csv"), original).ok());
    auto euroc = read_euroc_csv(dir.file("e.csv"));
    REQUIRE(euroc.ok());
    check_same(original, *euroc, true);

    REQUIRE(write_kitti(dir.file("k.txt"), original, dir.file("times.txt")).ok());
    auto kitti = read_kitti(dir.file("k.txt"), dir.file("times.txt"));
    REQUIRE(kitti.ok());
    check_same(original, *kitti, true);
    auto kitti_no_times = read_kitti(dir.file("k.txt"));
    REQUIRE(kitti_no_times.ok());
    CHECK_FALSE(kitti_no_times->has_stamps());
    check_same(original, *kitti_no_times, false);
}

TEST_CASE("trajectory io: TUM quaternion order is x y z w and EuRoC's is w x y z") {
    const test::TempDir dir;
    // A 90 degree turn about z: qz = qw = sqrt(1/2).
    test::write_file(dir.file("a.tum"), "# comment\n\n1.5 1 2 3 0 0 0.70710678 0.70710678\n");
    test::write_file(dir.file("a.csv"), "#timestamp,...\n1500000000, 1, 2, 3, 0.70710678, 0, 0, 0.70710678\n");
    for (const auto& result : {read_tum(dir.file("a.tum")), read_euroc_csv(dir.file("a.csv"))}) {
        REQUIRE(result.ok());
        REQUIRE(result->size() == 1);
        CHECK(result->stamps[0].ns == 1500000000);
        const Eigen::Vector3d x_rotated = result->poses[0].rotation() * Eigen::Vector3d::UnitX();
        CHECK(x_rotated.y() == doctest::Approx(1.0));
        CHECK(result->poses[0].translation().z() == doctest::Approx(3.0));
    }
}

TEST_CASE("trajectory io: bad files give errors naming file and line") {
    const test::TempDir dir;
    const auto write_and_read_tum = [&](const std::string& text) {
        test::write_file(dir.file("bad.tum"), text);
        return error_of(read_tum(dir.file("bad.tum")));
    };
    const std::string good = "1.0 0 0 0 0 0 0 1\n";

    CHECK(error_of(read_tum(dir.file("missing.tum"))).find("cannot open") != std::string::npos);
    CHECK(write_and_read_tum("").find("no data lines") != std::string::npos);
    CHECK(write_and_read_tum("# only a comment\n\n").find("no data lines") != std::string::npos);
    CHECK(write_and_read_tum(good + "2.0 0 0 0 0 0 1\n").find("bad.tum:2: 7 columns, expected 8") != std::string::npos);
    CHECK(write_and_read_tum(good + "2.0 0 nan 0 0 0 0 1\n").find("bad.tum:2: column 3: 'nan' is not finite") !=
          std::string::npos);
    CHECK(write_and_read_tum(good + "2.0 0 x1 0 0 0 0 1\n").find("bad.tum:2: column 3: 'x1' is not a number") !=
          std::string::npos);
    CHECK(write_and_read_tum("# header\n" + good + "0.5 0 0 0 0 0 0 1\n").find("bad.tum:3: time 0.5 s is before") !=
          std::string::npos);
    CHECK(write_and_read_tum("1.0 0 0 0 0 0 0 0\n").find("bad.tum:1: quaternion has norm 0") != std::string::npos);
    // Equal consecutive stamps occur in real ground truth (TUM fr2/desk) and are kept.
    CHECK(write_and_read_tum(good + good).empty());

    test::write_file(dir.file("bad.kitti"), "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 0 0 1 0 0 0 0 1\n");
    CHECK(error_of(read_kitti(dir.file("bad.kitti"))).find("bad.kitti:2: 11 columns, expected 12") !=
          std::string::npos);
    test::write_file(dir.file("bad.kitti"), "1 0 0 0 0 1 0 0 0 0 -1 0\n");
    CHECK(error_of(read_kitti(dir.file("bad.kitti"))).find("bad.kitti:1: the 3x3 block is not a rotation") !=
          std::string::npos);
    test::write_file(dir.file("one.kitti"), "1 0 0 0 0 1 0 0 0 0 1 0\n");
    test::write_file(dir.file("times.txt"), "0.0\n0.1\n");
    CHECK(error_of(read_kitti(dir.file("one.kitti"), dir.file("times.txt"))).find("2 times for the 1 poses") !=
          std::string::npos);
    test::write_file(dir.file("times.txt"), "0.2\n0.1\n");
    test::write_file(dir.file("two.kitti"), "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 0 0 1 0 0 0 0 1 0\n");
    CHECK(error_of(read_kitti(dir.file("two.kitti"), dir.file("times.txt"))).find("times.txt:2: time is before") !=
          std::string::npos);

    test::write_file(dir.file("bad.csv"), "#t,x\n1,0,0,0,1,0,0,0\n2,0,0,0,1,0,0\n");
    CHECK(error_of(read_euroc_csv(dir.file("bad.csv"))).find("bad.csv:3: 7 columns, expected 8") != std::string::npos);
    test::write_file(dir.file("bad.csv"), "1.5,0,0,0,1,0,0,0\n");
    CHECK(error_of(read_euroc_csv(dir.file("bad.csv"))).find("bad.csv:1: column 1: '1.5' is not a number") !=
          std::string::npos);
}

TEST_CASE("trajectory io: writers refuse what their format cannot hold") {
    const test::TempDir dir;
    Trajectory no_stamps = sample_trajectory();
    no_stamps.stamps.clear();
    CHECK(write_tum(dir.file("x.tum"), no_stamps).message().find("needs a time per pose") != std::string::npos);
    CHECK(write_tum(dir.file("x.tum"), Trajectory{}).message().find("no poses") != std::string::npos);
    CHECK(write_tum(dir.file("no-such-dir/x.tum"), sample_trajectory()).message().find("cannot open") !=
          std::string::npos);
    CHECK(write_kitti(dir.file("x.txt"), no_stamps).ok());
}

TEST_CASE("trajectory io: the evo test data reads with the expected sizes" *
          doctest::skip(!test::has_data("evo-testdata"))) {
    const std::string d = test::data_path("evo-testdata") + "/";
    auto kitti = read_kitti(d + "KITTI_00_gt.txt", d + "KITTI_00_gt_times.txt");
    REQUIRE(kitti.ok());
    CHECK(kitti->size() == 4541);
    CHECK(kitti->stamps[1].seconds() == doctest::Approx(0.1037359));
    CHECK(kitti->path_length() == doctest::Approx(3724.187).epsilon(1e-3));

    auto tum = read_tum(d + "freiburg1_xyz-groundtruth.txt");
    REQUIRE(tum.ok());
    CHECK(tum->size() == 3000);

    auto euroc = read_euroc_csv(d + "V102_groundtruth.csv");
    REQUIRE(euroc.ok());
    CHECK(euroc->size() == 16702);
    CHECK(euroc->stamps[0].ns == 1403715524907143168LL);
    CHECK(euroc->poses[0].translation().x() == doctest::Approx(0.515356));
}

TEST_CASE("trajectory io: KITTI poses.txt + times.txt and the TUM export of the same ground truth agree" *
          doctest::skip(!test::has_data("kitti-mini-straight"))) {
    const std::string d = test::data_path("kitti-mini-straight") + "/";
    auto kitti = read_kitti(d + "poses.txt", d + "times.txt");
    auto tum = read_tum(d + "groundtruth.tum");
    REQUIRE_MESSAGE(kitti.ok(), kitti.message());
    REQUIRE_MESSAGE(tum.ok(), tum.message());
    REQUIRE(kitti->size() == 51);
    check_same(*kitti, *tum, true, 1e-6);  // the TUM file holds 9 decimals
    CHECK(kitti->path_length() == doctest::Approx(59.86).epsilon(1e-3));
    CHECK(kitti->duration_s() == doctest::Approx(5.0));
}
