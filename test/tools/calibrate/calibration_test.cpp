#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "common/config/json_visitors.hpp"
#include "daemon/kuupvod_config.hpp"
#include "test/support/data.hpp"
#include "tools/calibrate/calibrate_cli.hpp"
#include "tools/calibrate/calibration.hpp"
#include "tools/calibrate/image_input.hpp"
#include "tools/synth/board_scene.hpp"

using namespace kuupvo;
using namespace kuupvo::calibrate;

namespace {

constexpr int kCalibrationViews = 30;
constexpr int kHeldOutViews = 10;

/// A 1280x720 board scene through a known lens: the first 30 views calibrate, the last 10 are held out.
synth::SynthParams lens_scene(CameraModelType model) {
    synth::SynthParams p;
    p.scene = synth::SceneType::board;
    p.frames = kCalibrationViews + kHeldOutViews;
    p.seed = 7;
    p.sensor.noise_sigma = 1.0;
    p.camera.model = model;
    p.camera.width = 1280;
    p.camera.height = 720;
    if (model == CameraModelType::kannala_brandt) {
        p.camera.fov_deg = 160;
        p.camera.distortion = {0.02, -0.01, 0.003, -0.0005};
    } else {
        p.camera.fov_deg = 90;
        p.camera.distortion = {-0.25, 0.07, 0.0005, -0.0003};
    }
    return p;
}

std::unique_ptr<synth::BoardScene> make_scene(const synth::SynthParams& params) {
    auto scene = synth::BoardScene::create(params);
    REQUIRE_MESSAGE(scene.ok(), scene.message());
    return std::move(scene).value();
}

void check_intrinsics(const CameraCalibration& recovered, const CameraCalibration& truth) {
    MESSAGE("recovered fx ", recovered.fx, " fy ", recovered.fy, " cx ", recovered.cx, " cy ", recovered.cy,
            "; true fx ", truth.fx, " fy ", truth.fy, " cx ", truth.cx, " cy ", truth.cy);
    const auto relative = [](double a, double b) { return std::abs(a - b) / std::abs(b); };
    CHECK(recovered.model == truth.model);
    CHECK(recovered.width == truth.width);
    CHECK(recovered.height == truth.height);
    CHECK(relative(recovered.fx, truth.fx) < 0.005);
    CHECK(relative(recovered.fy, truth.fy) < 0.005);
    CHECK(relative(recovered.cx, truth.cx) < 0.005);
    CHECK(relative(recovered.cy, truth.cy) < 0.005);
    REQUIRE(recovered.distortion.size() == truth.distortion.size());
}

/// The held-out views' corners as the detector finds them.
std::vector<vo::BoardCorners> held_out_corners(const synth::BoardScene& scene) {
    std::vector<vo::BoardCorners> views;
    for (int k = kCalibrationViews; k < scene.views(); ++k) {
        auto corners = scene.board().detect(scene.render(k));
        if (corners) views.push_back(*corners);
    }
    REQUIRE(views.size() >= kHeldOutViews - 2);
    return views;
}

void check_held_out(const CameraCalibration& recovered, const synth::BoardScene& scene) {
    auto camera = vo::CameraModel::create(recovered);
    REQUIRE_MESSAGE(camera.ok(), camera.message());
    auto check = held_out_errors(*camera, held_out_corners(scene));
    REQUIRE_MESSAGE(check.ok(), check.message());
    MESSAGE("held-out RMS reprojection error ", check->rms_px, " px over ", check->view_rms_px.size(), " views");
    CHECK(check->rms_px < 0.3);
    for (double e : check->view_rms_px) CHECK(e < 0.5);
}

/// Written with light compression: the test is about the images, not the file size.
void write_grey(const std::string& file, const cv::Mat& image) {
    REQUIRE(cv::imwrite(file, image, {cv::IMWRITE_PNG_COMPRESSION, 1}));
}

CalibrateOptions options_for(const std::string& input, const std::string& out) {
    auto options = parse_arguments({"--input", input, "--out", out});
    REQUIRE_MESSAGE(options.ok(), options.message());
    return *options;
}

std::string error_of_run(const CalibrateOptions& options) {
    auto run = run_calibration(options);
    return run ? std::string("(calibrated)") : run.message();
}

}  // namespace

TEST_CASE("calibrate: a 160 degree Kannala-Brandt lens is recovered from 30 chessboard renders, end to end") {
    kuupvo::test::TempDir dir;
    const auto scene = make_scene(lens_scene(CameraModelType::kannala_brandt));
    const std::string images = dir.file("images");
    std::filesystem::create_directories(images);
    for (int k = 0; k < kCalibrationViews; ++k) {
        char name[32];
        std::snprintf(name, sizeof name, "/view%02d.png", k);
        write_grey(images + name, scene->render(k));
    }
    auto run = run_calibration(options_for(images, dir.file("out")));
    REQUIRE_MESSAGE(run.ok(), run.message());
    const CameraCalibration truth = scene->camera().calibration();
    check_intrinsics(run->calibration.camera, truth);
    MESSAGE("RMS ", run->calibration.rms_px, " px over ", run->calibration.used.size(), " views, ",
            run->calibration.dropped.size(), " dropped; coverage ", run->coverage.image_fraction, ", rim ",
            run->coverage.rim_fraction);
    CHECK(run->calibration.rms_px < 0.3);
    CHECK(run->calibration.used.size() + run->calibration.dropped.size() >= kCalibrationViews - 2);
    check_held_out(run->calibration.camera, *scene);

    // The camera block loads through kuupvod's own config reader and is the calibration found.
    auto config = daemon::load_config(dir.file("out/camera.json"));
    REQUIRE_MESSAGE(config.ok(), config.message());
    CHECK(config::write(config->camera) == config::write(run->calibration.camera));
    CHECK(config->camera.calibrated);
    for (const char* file : {"coverage.png", "undistorted.png"}) {
        const cv::Mat image = cv::imread(dir.file(std::string("out/") + file), cv::IMREAD_UNCHANGED);
        REQUIRE_MESSAGE(!image.empty(), file);
        CHECK(image.cols == 1280);
        CHECK(image.rows == 720);
    }
    std::ifstream report(dir.file("out/report.txt"));
    const std::string text((std::istreambuf_iterator<char>(report)), std::istreambuf_iterator<char>());
    CHECK(text.find("RMS reprojection error") != std::string::npos);
    CHECK(text.find("view00.png") != std::string::npos);
    CHECK(text.find("coverage:") != std::string::npos);
}

TEST_CASE("calibrate: a pinhole radial-tangential lens is recovered from 30 chessboard renders") {
    const auto scene = make_scene(lens_scene(CameraModelType::pinhole_radtan));
    std::vector<BoardView> views;
    for (int k = 0; k < kCalibrationViews; ++k) {
        auto corners = scene->board().detect(scene->render(k));
        if (corners) views.push_back({"view " + std::to_string(k), *corners});
    }
    REQUIRE(views.size() >= kCalibrationViews - 2);
    CalibrationSettings settings;
    settings.model = CameraModelType::pinhole_radtan;
    auto calibration = calibrate::calibrate(views, cv::Size(1280, 720), settings);
    REQUIRE_MESSAGE(calibration.ok(), calibration.message());
    check_intrinsics(calibration->camera, scene->camera().calibration());
    MESSAGE("RMS ", calibration->rms_px, " px; distortion ", calibration->camera.distortion[0], " ",
            calibration->camera.distortion[1], " ", calibration->camera.distortion[2], " ",
            calibration->camera.distortion[3]);
    CHECK(calibration->rms_px < 0.3);
    check_held_out(calibration->camera, *scene);
}

TEST_CASE("calibrate: a view with misplaced corners is dropped as an outlier and named") {
    const auto scene = make_scene(lens_scene(CameraModelType::pinhole_radtan));
    std::vector<BoardView> views;
    for (int k = 0; k < 12; ++k) {
        auto corners = scene->board().detect(scene->render(k));
        REQUIRE(corners);
        views.push_back({"view " + std::to_string(k), *corners});
    }
    // A board bent out of shape: its corners shifted by up to 4 px.
    for (std::size_t i = 0; i < views[5].corners.image_points.size(); ++i)
        views[5].corners.image_points[i].x += static_cast<float>(4.0 * std::sin(0.7 * static_cast<double>(i)));
    CalibrationSettings settings;
    settings.model = CameraModelType::pinhole_radtan;
    auto calibration = calibrate::calibrate(views, cv::Size(1280, 720), settings);
    REQUIRE_MESSAGE(calibration.ok(), calibration.message());
    REQUIRE(calibration->dropped.size() == 1);
    CHECK(calibration->dropped[0].name == "view 5");
    CHECK(calibration->dropped[0].rms_px > 1.0);
    CHECK(calibration->used.size() == 11);
    CHECK(calibration->rms_px < 0.3);
}

TEST_CASE("calibrate: bad inputs give errors that name the cause") {
    kuupvo::test::TempDir dir;
    synth::SynthParams small = lens_scene(CameraModelType::kannala_brandt);
    small.camera.width = 640;
    small.camera.height = 360;
    small.frames = 2;
    small.board.min_span_deg = 50;  // large and square on to the camera: the detector finds it on a small image
    small.board.max_tilt_deg = 15;

    SUBCASE("no such folder") {
        CHECK(error_of_run(options_for(dir.file("missing"), dir.file("out"))).find("no such folder or video file") !=
              std::string::npos);
    }
    SUBCASE("a folder without images") {
        std::filesystem::create_directories(dir.file("empty"));
        CHECK(error_of_run(options_for(dir.file("empty"), dir.file("out"))).find("holds no image files") !=
              std::string::npos);
    }
    SUBCASE("a folder whose images cannot be read") {
        kuupvo::test::write_file(dir.file("broken/a.png"), "not a png");
        CHECK(error_of_run(options_for(dir.file("broken"), dir.file("out"))).find("cannot read the image folder") !=
              std::string::npos);
    }
    SUBCASE("a file that is no video") {
        kuupvo::test::write_file(dir.file("notes.txt"), "hello");
        CHECK(error_of_run(options_for(dir.file("notes.txt"), dir.file("out"))).find("cannot open as a video") !=
              std::string::npos);
    }
    SUBCASE("no board in any image") {
        std::filesystem::create_directories(dir.file("plain"));
        for (int k = 0; k < 3; ++k) {
            cv::Mat plain(360, 640, CV_8UC1, cv::Scalar(90 + 20 * k));
            write_grey(dir.file("plain/" + std::to_string(k) + ".png"), plain);
        }
        const std::string error = error_of_run(options_for(dir.file("plain"), dir.file("out")));
        CHECK(error.find("no board found in any of the 3 images") != std::string::npos);
        CHECK(error.find("a chessboard of 12x9 squares (11x8 inner corners)") != std::string::npos);
    }
    SUBCASE("too few usable views") {
        const auto scene = make_scene(small);
        std::filesystem::create_directories(dir.file("two"));
        write_grey(dir.file("two/0.png"), scene->render(0));
        write_grey(dir.file("two/1.png"), scene->render(1));
        write_grey(dir.file("two/2.png"), cv::Mat(360, 640, CV_8UC1, cv::Scalar(100)));
        const std::string error = error_of_run(options_for(dir.file("two"), dir.file("out")));
        CHECK(error.find("too few usable views: the board was found in 2 images") != std::string::npos);
        CHECK(error.find("--min-views") != std::string::npos);
    }
    SUBCASE("images of different sizes") {
        std::filesystem::create_directories(dir.file("mixed"));
        write_grey(dir.file("mixed/0.png"), cv::Mat(360, 640, CV_8UC1, cv::Scalar(100)));
        write_grey(dir.file("mixed/1.png"), cv::Mat(480, 640, CV_8UC1, cv::Scalar(100)));
        const std::string error = error_of_run(options_for(dir.file("mixed"), dir.file("out")));
        CHECK(error.find("inconsistent image sizes: 1.png is 640x480 but 0.png is 640x360") != std::string::npos);
    }
    CHECK(!std::filesystem::exists(dir.file("out/camera.json")));
}

TEST_CASE("calibrate CLI: flags set the board and the model, bad ones are named") {
    auto options = parse_arguments({"--input", "in", "--out", "out", "--board", "charuco", "--squares", "8x6",
                                    "--square-size", "0.04", "--marker-size", "0.03", "--dictionary", "4x4_50",
                                    "--model", "pinhole", "--k3", "--min-views", "12"});
    REQUIRE_MESSAGE(options.ok(), options.message());
    CHECK(options->board.type == vo::BoardPattern::charuco);
    CHECK(options->board.columns == 8);
    CHECK(options->board.rows == 6);
    CHECK(options->board.square_m == doctest::Approx(0.04));
    CHECK(options->board.marker_m == doctest::Approx(0.03));
    CHECK(options->board.dictionary == vo::ArucoDictionary::d4x4_50);
    CHECK(options->settings.model == CameraModelType::pinhole_radtan);
    CHECK(options->settings.estimate_k3);
    CHECK(options->settings.min_views == 12);
    CHECK(options->undistort_fov_deg == 0);

    const auto error_of = [](const std::vector<std::string>& arguments) {
        auto parsed = parse_arguments(arguments);
        return parsed ? std::string("(accepted)") : parsed.message();
    };
    CHECK(error_of({"--input", "a", "--out", "b", "--squares", "12"}).find("--squares takes COLUMNSxROWS") == 0);
    CHECK(error_of({"--input", "a", "--out", "b", "--squares", "2x9"}) == "board.columns: 2 is not in [3, 64]");
    CHECK(error_of({"--input", "a", "--out", "b", "--board", "hex"}).find("board.type: 'hex' is not one of") == 0);
    CHECK(error_of({"--input", "a", "--out", "b", "--board", "charuco", "--dictionary", "4x4_50", "--squares", "12x9"})
              .find("board.dictionary: holds fewer markers") == 0);
    CHECK(error_of({"--input", "a", "--out", "b", "--model", "fish"}).find("--model: 'fish' is not one of") == 0);
    CHECK(error_of({"--input", "a", "--out", "b", "--every", "0"}).find("--every: 0 is not a whole number") == 0);
    CHECK(error_of({"--input", "a", "--out", "b", "--k3"}).find("--k3 is for the pinhole model") == 0);
    CHECK(error_of({"--out", "b"}).find("no input") == 0);
    CHECK(error_of({"--input", "a"}).find("no output folder") == 0);
    CHECK(error_of({"--input", "a", "--out", "b", "--wobble", "1"}) == "unknown option '--wobble' (see --help)");
}

TEST_CASE("calibrate input: every n-th frame of a video, named by its index, as grey images") {
    kuupvo::test::TempDir dir;
    const std::string file = dir.file("views.avi");
    {
        cv::VideoWriter writer(file, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10.0, cv::Size(160, 90), true);
        REQUIRE(writer.isOpened());
        for (int i = 0; i < 7; ++i)
            writer.write(cv::Mat(90, 160, CV_8UC3, cv::Scalar(20 + 30 * i, 20 + 30 * i, 20 + 30 * i)));
    }
    std::vector<std::string> names;
    std::vector<int> greys;
    auto summary = for_each_image(file, 3, [&](const InputImage& image) {
        names.push_back(image.name);
        CHECK(image.grey.type() == CV_8UC1);
        greys.push_back(image.grey.at<std::uint8_t>(45, 80));
    });
    REQUIRE_MESSAGE(summary.ok(), summary.message());
    CHECK(summary->images == 3);
    CHECK(summary->size == cv::Size(160, 90));
    CHECK(names == std::vector<std::string>{"frame 0", "frame 3", "frame 6"});
    REQUIRE(greys.size() == 3);
    CHECK(std::abs(greys[1] - 110) <= 4);  // MJPG is lossy
}
