// The replay sources on the real datasets of ../shared/data (skipped, visibly, when absent).
#include <doctest/doctest.h>

#include <vector>

#include "capture/replay/open_replay.hpp"
#include "test/support/data.hpp"

using namespace kuupvo;
using namespace kuupvo::capture;

namespace {
std::vector<Frame> read_all(FrameSource& source) {
    std::vector<Frame> frames;
    for (;;) {
        Frame frame;
        auto next = source.next(frame);
        REQUIRE(next.ok());
        if (*next == NextFrame::end_of_stream) break;
        frames.push_back(std::move(frame));
    }
    return frames;
}
}  // namespace

TEST_CASE("replay: kitti-mini-straight opens with its frames, times and intrinsics" *
          doctest::skip(!test::has_data("kitti-mini-straight"))) {
    const std::string path = test::data_path("kitti-mini-straight");
    CHECK(detect_replay_format(path) == ReplayFormat::kitti);
    auto source = open_replay(path, ReplayConfig{});
    REQUIRE_MESSAGE(source.ok(), (source.ok() ? "" : source.message()));
    FrameSource& kitti = **source;
    CHECK(kitti.name() == "kitti:" + path);
    REQUIRE(kitti.frame_count() == 51u);
    REQUIRE(kitti.nominal_fps().has_value());
    CHECK(*kitti.nominal_fps() == doctest::Approx(10.0).epsilon(1e-3));  // times.txt: 0.1 s apart
    CHECK_FALSE(kitti.T_b_c().has_value());

    const auto calibration = kitti.calibration();
    REQUIRE(calibration.has_value());
    CHECK(calibration->model == CameraModelType::pinhole_radtan);
    CHECK(calibration->fx == doctest::Approx(707.0912).epsilon(1e-12));
    CHECK(calibration->fy == doctest::Approx(707.0912).epsilon(1e-12));
    CHECK(calibration->cx == doctest::Approx(601.8873).epsilon(1e-12));
    CHECK(calibration->cy == doctest::Approx(183.1104).epsilon(1e-12));
    CHECK(calibration->width == 1226);
    CHECK(calibration->height == 370);
    CHECK(calibration->distortion.empty());

    const auto frames = read_all(kitti);
    REQUIRE(frames.size() == 51);
    for (std::size_t i = 0; i < frames.size(); ++i) {
        CHECK(frames[i].sequence == i);
        CHECK(frames[i].capture_time.ns == static_cast<std::int64_t>(i) * 100'000'000);  // times.txt: 10 Hz from 0
        CHECK(frames[i].image.cols == 1226);
        CHECK(frames[i].image.rows == 370);
        CHECK(frames[i].image.type() == CV_8UC1);
    }
    CHECK(kitti.counters().frames_delivered == 51);
    CHECK(kitti.counters().images_skipped == 0);

    const auto ground_truth = find_ground_truth(path, ReplayFormat::automatic);
    REQUIRE(ground_truth.has_value());
    CHECK(ground_truth->file.filename() == "poses.txt");
    CHECK(ground_truth->format == kuupvo::TrajectoryFormat::kitti);
}

TEST_CASE("replay: euroc-v101-micro opens with its frames, times, intrinsics, distortion and T_BS" *
          doctest::skip(!test::has_data("euroc-v101-micro"))) {
    const std::string path = test::data_path("euroc-v101-micro");
    CHECK(detect_replay_format(path) == ReplayFormat::euroc);
    auto source = open_replay(path, ReplayConfig{});
    REQUIRE_MESSAGE(source.ok(), (source.ok() ? "" : source.message()));
    FrameSource& euroc = **source;
    REQUIRE(euroc.frame_count() == 95u);

    const auto calibration = euroc.calibration();
    REQUIRE(calibration.has_value());
    CHECK(calibration->model == CameraModelType::pinhole_radtan);
    CHECK(calibration->width == 752);
    CHECK(calibration->height == 480);
    CHECK(calibration->fx == doctest::Approx(458.654).epsilon(1e-12));
    CHECK(calibration->fy == doctest::Approx(457.296).epsilon(1e-12));
    CHECK(calibration->cx == doctest::Approx(367.215).epsilon(1e-12));
    CHECK(calibration->cy == doctest::Approx(248.375).epsilon(1e-12));
    REQUIRE(calibration->distortion.size() == 4);
    CHECK(calibration->distortion[0] == doctest::Approx(-0.28340811).epsilon(1e-12));
    CHECK(calibration->distortion[1] == doctest::Approx(0.07395907).epsilon(1e-12));
    CHECK(calibration->distortion[2] == doctest::Approx(0.00019359).epsilon(1e-12));
    CHECK(calibration->distortion[3] == doctest::Approx(1.76187114e-05).epsilon(1e-12));

    // T_BS of cam0/sensor.yaml: the camera's x axis is nearly the body's y axis.
    const auto T_b_c = euroc.T_b_c();
    REQUIRE(T_b_c.has_value());
    CHECK(T_b_c->translation().x() == doctest::Approx(-0.0216401454975));
    CHECK(T_b_c->translation().y() == doctest::Approx(-0.064676986768));
    CHECK(T_b_c->translation().z() == doctest::Approx(0.00981073058949));
    CHECK(T_b_c->rotation_matrix()(1, 0) == doctest::Approx(0.999557249008).epsilon(1e-6));
    CHECK(T_b_c->rotation_matrix()(0, 1) == doctest::Approx(-0.999880929698).epsilon(1e-6));

    const auto frames = read_all(euroc);
    REQUIRE(frames.size() == 95);
    CHECK(frames.front().capture_time.ns == 1403715273262142976);
    CHECK(frames[1].capture_time.ns == 1403715273312143104);
    CHECK(seconds_between(frames.back().capture_time, frames.front().capture_time) ==
          doctest::Approx(4.7).epsilon(1e-6));
    for (const auto& frame : frames) {
        CHECK(frame.image.cols == 752);
        CHECK(frame.image.rows == 480);
        CHECK(frame.image.type() == CV_8UC1);
    }
    CHECK(euroc.counters().images_skipped == 0);

    const auto ground_truth = find_ground_truth(path, ReplayFormat::euroc);
    REQUIRE(ground_truth.has_value());
    CHECK(ground_truth->file.filename() == "groundtruth_tum.txt");
    CHECK(ground_truth->format == kuupvo::TrajectoryFormat::tum);

    // The cam0 folder itself is a EuRoC path too.
    auto camera_folder = open_replay(path + "/cam0", ReplayConfig{});
    REQUIRE(camera_folder.ok());
    CHECK((*camera_folder)->frame_count() == 95u);
}
