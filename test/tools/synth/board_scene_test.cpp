#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <opencv2/imgcodecs.hpp>

#include "common/config/json_visitors.hpp"
#include "test/support/data.hpp"
#include "tools/synth/board_scene.hpp"
#include "tools/synth/synth_cli.hpp"

using namespace kuupvo;
using namespace kuupvo::synth;

namespace {

SynthParams board_scene(vo::BoardPattern pattern, int views) {
    SynthParams p;
    p.scene = SceneType::board;
    p.frames = views;
    p.seed = 3;
    p.sensor.noise_sigma = 1.0;
    p.camera.distortion = {0.02, -0.01, 0.003, -0.0005};
    p.board.pattern.type = pattern;
    p.board.partial_views = pattern == vo::BoardPattern::charuco;
    return p;
}

std::unique_ptr<BoardScene> make_scene(const SynthParams& params) {
    auto scene = BoardScene::create(params);
    REQUIRE_MESSAGE(scene.ok(), scene.message());
    return std::move(scene).value();
}

/// Distance [px] from each detected corner to the nearest inner corner of the board as the true lens projects it.
std::vector<double> corner_errors(const BoardScene& scene, int view, const vo::BoardCorners& found) {
    std::vector<Eigen::Vector2d> truth;
    for (const Eigen::Vector3d& p_p : scene.inner_corners_in_print()) {
        const auto uv = scene.camera().project(scene.pattern_pose(view) * p_p);
        if (uv) truth.push_back(*uv);
    }
    std::vector<double> errors;
    for (const cv::Point2f& p : found.image_points) {
        double nearest = 1e9;
        for (const Eigen::Vector2d& t : truth) nearest = std::min(nearest, (t - Eigen::Vector2d(p.x, p.y)).norm());
        errors.push_back(nearest);
    }
    return errors;
}

/// `worst_px`: a ChArUco corner's refinement window must stay clear of the markers, so one seen at a slant gets a
/// small window and a looser fit.
void check_corners_on_truth(vo::BoardPattern pattern, double worst_px) {
    const auto scene = make_scene(board_scene(pattern, 4));
    double sum = 0, worst = 0;
    std::size_t n = 0;
    for (int view = 0; view < scene->views(); ++view) {
        const auto found = scene->board().detect(scene->render(view));
        REQUIRE_MESSAGE(found, "view ", view);
        for (double e : corner_errors(*scene, view, *found)) {
            sum += e * e;
            worst = std::max(worst, e);
            ++n;
        }
    }
    const double rms = std::sqrt(sum / static_cast<double>(n));
    MESSAGE(name_of(pattern, vo::kBoardPatternNames), ": ", n, " corners detected, RMS ", rms, " px, worst ", worst,
            " px from the true projection");
    CHECK(rms < 0.15);
    CHECK(worst < worst_px);
}

}  // namespace

TEST_CASE("synth board: detected chessboard corners lie on the true lens projection of the board's corners") {
    check_corners_on_truth(vo::BoardPattern::chessboard, 0.5);
}

TEST_CASE("synth board: detected ChArUco corners lie on the true lens projection, in partial views too") {
    check_corners_on_truth(vo::BoardPattern::charuco, 1.0);
}

TEST_CASE("synth board: views keep the whole board in the image, renders repeat, the folder has the layout") {
    SynthParams params = board_scene(vo::BoardPattern::chessboard, 3);
    params.camera.width = 640;
    params.camera.height = 360;
    const auto scene = make_scene(params);
    int outside = 0;
    for (int view = 0; view < scene->views(); ++view) {
        for (const Eigen::Vector3d& p_p : scene->inner_corners_in_print()) {
            const auto uv = scene->camera().project(scene->pattern_pose(view) * p_p);
            outside += !uv || uv->x() < 0 || uv->y() < 0 || uv->x() > 639 || uv->y() > 359;
        }
    }
    CHECK(outside == 0);
    const cv::Mat first = scene->render(1);
    CHECK(cv::norm(first, make_scene(params)->render(1), cv::NORM_INF) == 0);

    kuupvo::test::TempDir dir;
    REQUIRE(write_board_views(*scene, dir.path()).ok());
    for (int k = 0; k < 3; ++k) {
        const cv::Mat image = cv::imread(dir.file("image_0/00000" + std::to_string(k) + ".png"), cv::IMREAD_UNCHANGED);
        REQUIRE(!image.empty());
        CHECK(image.type() == CV_8UC1);
        CHECK(image.cols == 640);
    }
    auto camera = config::parse_file(dir.file("camera.json"));
    REQUIRE(camera.ok());
    auto calibration = config::read(camera->at("camera"), CameraCalibration{}, "camera");
    REQUIRE(calibration.ok());
    CHECK(config::write(*calibration) == config::write(scene->camera().calibration()));
    std::ifstream poses(dir.file("board_poses.txt"));
    int lines = 0;
    for (std::string line; std::getline(poses, line);) {
        std::istringstream numbers(line);
        double x;
        int count = 0;
        while (numbers >> x) ++count;
        CHECK(count == 12);
        ++lines;
    }
    CHECK(lines == 3);
    auto written = config::parse_file(dir.file("params.json"));
    REQUIRE(written.ok());
    auto read = config::read(*written, SynthParams{});
    REQUIRE_MESSAGE(read.ok(), read.message());
    CHECK(read->scene == SceneType::board);
}

TEST_CASE("synth board: a board that cannot fit the image is an error that says what to change") {
    SynthParams params = board_scene(vo::BoardPattern::chessboard, 2);
    params.camera.width = 320;
    params.camera.height = 180;
    params.board.min_span_deg = params.board.max_span_deg = 170;
    auto scene = BoardScene::create(params);
    REQUIRE_FALSE(scene.ok());
    CHECK(scene.message().find("board: found no pose for view 0") == 0);
    CHECK(scene.message().find("board.min_span_deg") != std::string::npos);

    SynthParams chessboard_partial = board_scene(vo::BoardPattern::chessboard, 2);
    chessboard_partial.board.partial_views = true;
    auto read = config::read(nlohmann::json::parse(config::write(chessboard_partial).dump()), SynthParams{});
    REQUIRE_FALSE(read.ok());
    CHECK(read.message().find("board.partial_views: needs a ChArUco pattern") == 0);
}

TEST_CASE("synth CLI: --scene board and --board choose the board scene and its pattern") {
    auto options = parse_arguments({"--scene", "board", "--board", "charuco", "--set", "board.partial_views=true",
                                    "--set", "board.pattern.columns=8", "--frames", "5", "--out", "x"});
    REQUIRE_MESSAGE(options.ok(), options.message());
    CHECK(options->params.scene == SceneType::board);
    CHECK(options->params.board.pattern.type == vo::BoardPattern::charuco);
    CHECK(options->params.board.partial_views);
    CHECK(options->params.board.pattern.columns == 8);
    auto bad = parse_arguments({"--scene", "board", "--board", "hexagons", "--out", "x"});
    REQUIRE_FALSE(bad.ok());
    CHECK(bad.message().find("board.pattern.type: 'hexagons' is not one of: chessboard, charuco") == 0);
}
