// The replay layouts on small folders made in a temp dir: detection, reading, and every kind of bad input.
#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "capture/replay/open_replay.hpp"
#include "test/support/data.hpp"

namespace fs = std::filesystem;
using namespace kuupvo;
using namespace kuupvo::capture;

namespace {

constexpr int kWidth = 64;
constexpr int kHeight = 48;

/// A grey image whose mean brightness encodes `index`, so tests can tell frames apart.
cv::Mat test_image(int index, int channels = 1) {
    cv::Mat image(kHeight, kWidth, channels == 1 ? CV_8UC1 : CV_8UC3, cv::Scalar::all(20 + 30 * index));
    cv::rectangle(image, cv::Rect(8, 8, 16, 16), cv::Scalar::all(255), cv::FILLED);
    return image;
}

void write_png(const std::string& file, const cv::Mat& image) {
    fs::create_directories(fs::path(file).parent_path());
    REQUIRE(cv::imwrite(file, image));
}

std::string numbered(const std::string& folder, int index, const char* extension = ".png") {
    char name[32];
    std::snprintf(name, sizeof name, "%06d%s", index, extension);
    return folder + "/" + name;
}

std::string times_text(int count, double dt = 0.05) {
    std::string text;
    for (int i = 0; i < count; ++i) text += std::to_string(i * dt) + "\n";
    return text;
}

const char* kCameraJson = R"({"camera": {"model": "kannala_brandt", "width": 64, "height": 48, "fx": 20.5,
    "fy": 20.25, "cx": 31.5, "cy": 23.5, "distortion": [0.01, -0.002, 0.0003, -0.00004]}})";

/// A kuupvo-synth output folder with `count` frames.
void make_synthetic(const test::TempDir& dir, int count) {
    for (int i = 0; i < count; ++i) write_png(numbered(dir.file("image_0"), i), test_image(i));
    test::write_file(dir.file("times.txt"), times_text(count));
    test::write_file(dir.file("camera.json"), kCameraJson);
    test::write_file(dir.file("poses.txt"), "");
    test::write_file(dir.file("groundtruth.txt"), "");
}

/// A KITTI odometry folder with `count` frames.
void make_kitti(const test::TempDir& dir, int count) {
    for (int i = 0; i < count; ++i) write_png(numbered(dir.file("image_0"), i), test_image(i));
    test::write_file(dir.file("times.txt"), times_text(count, 0.1));
    test::write_file(dir.file("calib.txt"),
                     "P0: 50.5 0 31.25 0 0 50.5 23.75 0 0 0 1 0\nP1: 50.5 0 31.25 -20 0 50.5 23.75 0 0 0 1 0\n");
}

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

std::string open_error(const fs::path& path, ReplayConfig config = {}) {
    auto source = open_replay(path, config);
    REQUIRE_FALSE(source.ok());
    return source.message();
}

ReplayConfig forced(ReplayFormat format) {
    ReplayConfig config;
    config.format = format;
    return config;
}

}  // namespace

TEST_CASE("replay: the kuupvo-synth layout opens with camera.json, times and images") {
    test::TempDir dir;
    make_synthetic(dir, 4);
    CHECK(detect_replay_format(dir.path()) == ReplayFormat::synthetic);
    auto source = open_replay(dir.path(), ReplayConfig{});
    REQUIRE_MESSAGE(source.ok(), (source.ok() ? "" : source.message()));
    CHECK((*source)->frame_count() == 4u);
    const auto calibration = (*source)->calibration();
    REQUIRE(calibration.has_value());
    CHECK(calibration->model == CameraModelType::kannala_brandt);
    CHECK(calibration->fx == 20.5);
    CHECK(calibration->fy == 20.25);
    CHECK(calibration->distortion == std::vector<double>{0.01, -0.002, 0.0003, -0.00004});

    const auto frames = read_all(**source);
    REQUIRE(frames.size() == 4);
    for (int i = 0; i < 4; ++i) {
        CHECK(frames[i].capture_time.ns == i * 50'000'000);
        CHECK(frames[i].image.at<std::uint8_t>(40, 40) == 20 + 30 * i);
        CHECK(frames[i].source == "synthetic:" + dir.path());
    }
    // End of stream stays the end.
    Frame frame;
    auto after = (*source)->next(frame);
    REQUIRE(after.ok());
    CHECK(*after == NextFrame::end_of_stream);

    const auto ground_truth = find_ground_truth(dir.path(), ReplayFormat::automatic);
    REQUIRE(ground_truth.has_value());
    CHECK(ground_truth->file.filename() == "groundtruth.txt");
    CHECK(ground_truth->format == kuupvo::TrajectoryFormat::tum);
}

TEST_CASE("replay: a bad camera.json is an error naming the file and the key") {
    test::TempDir dir;
    make_synthetic(dir, 2);
    SUBCASE("out of range") {
        test::write_file(dir.file("camera.json"), R"({"camera": {"fx": -3}})");
        const auto message = open_error(dir.path());
        CHECK(message.find("camera.json") != std::string::npos);
        CHECK(message.find("camera.fx") != std::string::npos);
    }
    SUBCASE("unknown key") {
        test::write_file(dir.file("camera.json"), R"({"camera": {"fxx": 3}})");
        CHECK(open_error(dir.path()).find("camera.fxx") != std::string::npos);
    }
    SUBCASE("no camera block") {
        test::write_file(dir.file("camera.json"), R"({})");
        CHECK(open_error(dir.path()).find("{\"camera\"") != std::string::npos);
    }
    SUBCASE("not JSON") {
        test::write_file(dir.file("camera.json"), "{\"camera\": {\n  \"fx\": ,\n}}");
        const auto message = open_error(dir.path());
        CHECK(message.find("camera.json") != std::string::npos);
        CHECK(message.find("line 2") != std::string::npos);
    }
    SUBCASE("size differs from the images") {
        test::write_file(dir.file("camera.json"), R"({"camera": {"width": 640, "height": 480}})");
        const auto message = open_error(dir.path());
        CHECK(message.find("64x48") != std::string::npos);
        CHECK(message.find("640x480") != std::string::npos);
    }
}

TEST_CASE("replay: KITTI layout reads P0 and takes the image size from the images") {
    test::TempDir dir;
    make_kitti(dir, 3);
    CHECK(detect_replay_format(dir.path()) == ReplayFormat::kitti);
    auto source = open_replay(dir.path(), ReplayConfig{});
    REQUIRE_MESSAGE(source.ok(), (source.ok() ? "" : source.message()));
    const auto calibration = (*source)->calibration();
    REQUIRE(calibration.has_value());
    CHECK(calibration->fx == 50.5);
    CHECK(calibration->cx == 31.25);
    CHECK(calibration->cy == 23.75);
    CHECK(calibration->width == kWidth);
    CHECK(calibration->height == kHeight);
    CHECK(read_all(**source).size() == 3);
}

TEST_CASE("replay: KITTI image_2 is colour, read as grey unless asked otherwise, with P2") {
    test::TempDir dir;
    for (int i = 0; i < 2; ++i) write_png(numbered(dir.file("image_2"), i), test_image(i, 3));
    test::write_file(dir.file("times.txt"), times_text(2));
    test::write_file(dir.file("calib.txt"), "P0: 1 0 1 0 0 1 1 0 0 0 1 0\nP2: 60 0 30 4 0 61 22 0 0 0 1 0\n");
    auto grey = open_replay(dir.path(), ReplayConfig{});
    REQUIRE_MESSAGE(grey.ok(), (grey.ok() ? "" : grey.message()));
    CHECK((*grey)->calibration()->fx == 60);
    CHECK((*grey)->calibration()->fy == 61);
    CHECK(read_all(**grey).front().image.type() == CV_8UC1);

    ReplayConfig keep_colour;
    keep_colour.colour_to_grey = false;
    auto colour = open_replay(dir.path(), keep_colour);
    REQUIRE(colour.ok());
    CHECK(read_all(**colour).front().image.type() == CV_8UC3);
}

TEST_CASE("replay: bad times.txt and count mismatches are errors at open naming file and line") {
    test::TempDir dir;
    make_kitti(dir, 3);
    SUBCASE("unparsable line") {
        test::write_file(dir.file("times.txt"), "0.0\n0.1x\n0.2\n");
        const auto message = open_error(dir.path());
        CHECK(message.find("times.txt:2:") != std::string::npos);
        CHECK(message.find("0.1x") != std::string::npos);
    }
    SUBCASE("fewer times than images") {
        test::write_file(dir.file("times.txt"), times_text(2));
        const auto message = open_error(dir.path());
        CHECK(message.find("has 2 timestamps") != std::string::npos);
        CHECK(message.find("3 images") != std::string::npos);
    }
    SUBCASE("more times than images (truncated sequence)") {
        fs::remove(numbered(dir.file("image_0"), 2));
        test::write_file(dir.file("times.txt"), times_text(3));
        CHECK(open_error(dir.path()).find("has 3 timestamps but") != std::string::npos);
    }
    SUBCASE("time going backwards") {
        test::write_file(dir.file("times.txt"), "0.0\n# a comment line\n0.2\n0.1\n");
        CHECK(open_error(dir.path()).find("times.txt:4: time does not increase") != std::string::npos);
    }
    SUBCASE("empty") {
        test::write_file(dir.file("times.txt"), "");
        CHECK(open_error(dir.path()).find("times.txt: no timestamps") != std::string::npos);
    }
}

TEST_CASE("replay: a garbage calib.txt is an error naming file and line") {
    test::TempDir dir;
    make_kitti(dir, 2);
    SUBCASE("not a number") {
        test::write_file(dir.file("calib.txt"), "P0: 50 0 30 0 0 50 zz 0 0 0 1 0\n");
        const auto message = open_error(dir.path());
        CHECK(message.find("calib.txt:1:") != std::string::npos);
        CHECK(message.find("'zz'") != std::string::npos);
    }
    SUBCASE("no colon") {
        test::write_file(dir.file("calib.txt"), "P1: 1 0 1 0 0 1 1 0 0 0 1 0\n\x01\x02garbage\n");
        CHECK(open_error(dir.path()).find("calib.txt:2: expected 'NAME: numbers'") != std::string::npos);
    }
    SUBCASE("too few numbers") {
        test::write_file(dir.file("calib.txt"), "P0: 50 0 30 0 0 50\n");
        CHECK(open_error(dir.path()).find("expected 12 numbers") != std::string::npos);
    }
    SUBCASE("no P0") {
        test::write_file(dir.file("calib.txt"), "P1: 50 0 30 0 0 50 20 0 0 0 1 0\n");
        CHECK(open_error(dir.path()).find("no P0 line") != std::string::npos);
    }
}

TEST_CASE("replay: corrupt, truncated and odd-sized images mid-sequence are skipped and counted") {
    test::TempDir dir;
    make_synthetic(dir, 6);
    // Frame 1: not an image at all. Frame 3: a real PNG cut in half. Frame 4: another size.
    test::write_file(numbered(dir.file("image_0"), 1), "this is not a PNG");
    {
        std::ifstream in(numbered(dir.file("image_0"), 3), std::ios::binary);
        const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        test::write_file(numbered(dir.file("image_0"), 3), bytes.substr(0, bytes.size() / 2));
    }
    write_png(numbered(dir.file("image_0"), 4), cv::Mat(10, 10, CV_8UC1, cv::Scalar(7)));

    auto source = open_replay(dir.path(), ReplayConfig{});
    REQUIRE_MESSAGE(source.ok(), (source.ok() ? "" : source.message()));
    CHECK((*source)->frame_count() == 6u);
    const auto frames = read_all(**source);
    REQUIRE(frames.size() == 3);
    CHECK(frames[0].sequence == 0);
    CHECK(frames[1].sequence == 2);
    CHECK(frames[2].sequence == 5);
    CHECK(frames[2].capture_time.ns == 250'000'000);
    CHECK((*source)->counters().frames_delivered == 3);
    CHECK((*source)->counters().images_skipped == 3);
}

TEST_CASE("replay: a sequence whose first images are unreadable starts at the first good one") {
    test::TempDir dir;
    make_synthetic(dir, 3);
    test::write_file(numbered(dir.file("image_0"), 0), "garbage");
    auto source = open_replay(dir.path(), ReplayConfig{});
    REQUIRE_MESSAGE(source.ok(), (source.ok() ? "" : source.message()));
    const auto frames = read_all(**source);
    REQUIRE(frames.size() == 2);
    CHECK(frames[0].sequence == 1);
    CHECK((*source)->counters().images_skipped == 1);

    SUBCASE("none readable is an error at open") {
        for (int i = 0; i < 3; ++i) test::write_file(numbered(dir.file("image_0"), i), "garbage");
        CHECK(open_error(dir.path()).find("none of the 3 images can be read") != std::string::npos);
    }
}

TEST_CASE("replay: missing and empty folders are clear errors") {
    test::TempDir dir;
    CHECK(open_error(dir.file("nowhere")).find("no such file or folder") != std::string::npos);
    CHECK_FALSE(detect_replay_format(dir.path()).has_value());
    CHECK(open_error(dir.path()).find("not a known replay layout") != std::string::npos);
    CHECK(open_error(dir.path(), forced(ReplayFormat::folder)).find("holds no image files") != std::string::npos);
    CHECK(open_error(dir.path(), forced(ReplayFormat::kitti)).find("needs image_0/ or image_2/") != std::string::npos);
    CHECK(open_error(dir.path(), forced(ReplayFormat::euroc)).find("needs [mav0/]cam0/data.csv") != std::string::npos);

    fs::create_directories(dir.file("image_0"));
    test::write_file(dir.file("times.txt"), "");
    test::write_file(dir.file("calib.txt"), "");
    CHECK(open_error(dir.path()).find("image_0: holds no image files") != std::string::npos);
}

TEST_CASE("replay: EuRoC layout from a temp folder, and its errors") {
    test::TempDir dir;
    const std::string camera = dir.file("mav0/cam0");
    std::string csv = "#timestamp [ns],filename\n";
    for (int i = 0; i < 3; ++i) {
        const std::string name = std::to_string(1000 + i * 50) + ".png";
        write_png(camera + "/data/" + name, test_image(i));
        csv += std::to_string(1000 + i * 50) + "," + name + "\n";
    }
    test::write_file(camera + "/data.csv", csv);
    const std::string yaml =
        "%YAML:1.0\ncamera_model: pinhole\nresolution: [64, 48]\nintrinsics: [40.0, 41.0, 31.5, 23.5]\n"
        "distortion_model: equidistant\ndistortion_coefficients: [0.1, 0.01, 0.001, 0.0001]\n"
        "T_BS:\n  cols: 4\n  rows: 4\n  data: [1, 0, 0, 0.5, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]\n";
    test::write_file(camera + "/sensor.yaml", yaml);

    CHECK(detect_replay_format(dir.path()) == ReplayFormat::euroc);
    SUBCASE("good") {
        auto source = open_replay(dir.path(), ReplayConfig{});
        REQUIRE_MESSAGE(source.ok(), (source.ok() ? "" : source.message()));
        CHECK((*source)->calibration()->model == CameraModelType::kannala_brandt);
        CHECK((*source)->T_b_c()->translation().x() == 0.5);
        const auto frames = read_all(**source);
        REQUIRE(frames.size() == 3);
        CHECK(frames[2].capture_time.ns == 1100);
    }
    SUBCASE("bad data.csv line") {
        test::write_file(camera + "/data.csv", csv + "12x4,foo.png\n");
        CHECK(open_error(dir.path()).find("data.csv:5:") != std::string::npos);
    }
    SUBCASE("sensor.yaml that is not YAML") {
        test::write_file(camera + "/sensor.yaml", "%YAML:1.0\nintrinsics: [1, 2\nresolution: {\n");
        const auto message = open_error(dir.path());
        CHECK(message.find("sensor.yaml") != std::string::npos);
        CHECK(message.find("cannot parse") != std::string::npos);
    }
    SUBCASE("sensor.yaml with a wrong key") {
        test::write_file(camera + "/sensor.yaml",
                         "%YAML:1.0\ncamera_model: pinhole\ndistortion_model: radtan\n"
                         "resolution: [64, 48]\nintrinsics: [40.0, 41.0, 31.5]\n");
        CHECK(open_error(dir.path()).find("sensor.yaml: intrinsics: expected a list of 4 numbers") !=
              std::string::npos);
    }
    SUBCASE("sensor.yaml resolution differs from the images") {
        std::string other = yaml;
        other.replace(other.find("[64, 48]"), 8, "[752, 480]");
        test::write_file(camera + "/sensor.yaml", other);
        CHECK(open_error(dir.path()).find("752x480") != std::string::npos);
    }
}

TEST_CASE("replay: TUM rgb.txt and the TUM mono layout with camera.txt") {
    test::TempDir dir;
    SUBCASE("rgb.txt") {
        write_png(dir.file("rgb/1.5.png"), test_image(0));
        write_png(dir.file("rgb/1.6.png"), test_image(1));
        test::write_file(dir.file("rgb.txt"),
                         "# color images\n# timestamp filename\n1.5 rgb/1.5.png\n1.6 rgb/1.6.png\n");
        CHECK(detect_replay_format(dir.path()) == ReplayFormat::tum);
        auto source = open_replay(dir.path(), ReplayConfig{});
        REQUIRE_MESSAGE(source.ok(), (source.ok() ? "" : source.message()));
        CHECK_FALSE((*source)->calibration().has_value());
        const auto frames = read_all(**source);
        REQUIRE(frames.size() == 2);
        CHECK(frames[1].capture_time.ns == 1'600'000'000);
    }
    SUBCASE("mono layout") {
        for (int i = 0; i < 3; ++i) write_png(numbered(dir.file("images"), i, ".jpg"), test_image(i));
        test::write_file(dir.file("times.txt"), "00000 10.0 5.2\n00001 10.05 5.2\n00002 10.1 5.3\n");
        SUBCASE("relative pinhole (DSO's FOV format with omega 0)") {
            test::write_file(dir.file("camera.txt"), "0.5 0.5 0.5 0.5 0\n64 48\ncrop\n64 48\n");
            CHECK(detect_replay_format(dir.path()) == ReplayFormat::tum);
            auto source = open_replay(dir.path(), ReplayConfig{});
            REQUIRE_MESSAGE(source.ok(), (source.ok() ? "" : source.message()));
            const auto calibration = (*source)->calibration();
            REQUIRE(calibration.has_value());
            CHECK(calibration->fx == 32.0);
            CHECK(calibration->fy == 24.0);
            CHECK(calibration->cx == 31.5);
            CHECK(calibration->cy == 23.5);
            const auto frames = read_all(**source);
            REQUIRE(frames.size() == 3);
            CHECK(frames[1].capture_time.ns == 10'050'000'000);
        }
        SUBCASE("RadTan in pixels") {
            test::write_file(dir.file("camera.txt"), "RadTan 40 41 31 23 0.1 0.01 0.001 0.002\n64 48\n");
            auto source = open_replay(dir.path(), ReplayConfig{});
            REQUIRE_MESSAGE(source.ok(), (source.ok() ? "" : source.message()));
            CHECK((*source)->calibration()->fx == 40);
            CHECK((*source)->calibration()->distortion == std::vector<double>{0.1, 0.01, 0.001, 0.002});
        }
        SUBCASE("the FOV model with omega != 0 is refused") {
            test::write_file(dir.file("camera.txt"), "0.5 0.5 0.5 0.5 0.9\n64 48\n");
            CHECK(open_error(dir.path()).find("camera.txt:1: FOV with omega = 0.9") != std::string::npos);
        }
        SUBCASE("garbage size line") {
            test::write_file(dir.file("camera.txt"), "Pinhole 40 41 31 23 0\nsixty-four 48\n");
            CHECK(open_error(dir.path()).find("camera.txt:2:") != std::string::npos);
        }
    }
}

TEST_CASE("replay: a plain image folder is read in name order at replay.fps") {
    test::TempDir dir;
    write_png(dir.file("b.png"), test_image(1));
    write_png(dir.file("a.png"), test_image(0));
    write_png(dir.file("c.PNG"), test_image(2, 3));
    test::write_file(dir.file("notes.txt"), "not an image");
    CHECK(detect_replay_format(dir.path()) == ReplayFormat::folder);
    ReplayConfig config;
    config.fps = 4.0;
    auto source = open_replay(dir.path(), config);
    REQUIRE_MESSAGE(source.ok(), (source.ok() ? "" : source.message()));
    CHECK((*source)->frame_count() == 3u);
    CHECK((*source)->nominal_fps() == doctest::Approx(4.0));
    CHECK_FALSE((*source)->calibration().has_value());
    const auto frames = read_all(**source);
    REQUIRE(frames.size() == 3);
    for (int i = 0; i < 3; ++i) {
        CHECK(frames[i].capture_time.ns == i * 250'000'000);
        CHECK(frames[i].image.type() == CV_8UC1);
        CHECK(frames[i].image.at<std::uint8_t>(40, 40) == 20 + 30 * i);
    }
}

TEST_CASE("replay: a video file is decoded frame by frame") {
    test::TempDir dir;
    const std::string file = dir.file("clip.avi");
    {
        cv::VideoWriter writer(file, cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 25.0, cv::Size(kWidth, kHeight),
                               true);
        REQUIRE(writer.isOpened());
        for (int i = 0; i < 5; ++i) writer.write(test_image(i, 3));
    }
    CHECK(detect_replay_format(file) == ReplayFormat::video);
    auto source = open_replay(file, ReplayConfig{});
    REQUIRE_MESSAGE(source.ok(), (source.ok() ? "" : source.message()));
    CHECK((*source)->frame_count() == 5u);
    CHECK((*source)->nominal_fps() == doctest::Approx(25.0));
    const auto frames = read_all(**source);
    REQUIRE(frames.size() == 5);
    for (int i = 0; i < 5; ++i) {
        CHECK(frames[i].sequence == static_cast<std::uint64_t>(i));
        CHECK(frames[i].capture_time.ns == i * 40'000'000);
        CHECK(frames[i].image.type() == CV_8UC1);
        CHECK(frames[i].image.cols == kWidth);
        // MJPG is lossy: the flat background comes back within a few grey levels.
        CHECK(std::abs(frames[i].image.at<std::uint8_t>(40, 40) - (20 + 30 * i)) <= 4);
    }
    CHECK((*source)->counters().frames_delivered == 5);

    SUBCASE("a file that is not a video") {
        test::write_file(dir.file("broken.avi"), "RIFF not really a video");
        CHECK(open_error(dir.file("broken.avi")).find("broken.avi") != std::string::npos);
    }
}
