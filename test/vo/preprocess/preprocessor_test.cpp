#include <doctest/doctest.h>

#include <cmath>

#include <opencv2/imgproc.hpp>

#include "common/config/json_visitors.hpp"
#include "test/support/test_cameras.hpp"
#include "vo/preprocess/preprocessor.hpp"

using kuupvo::CameraCalibration;
using kuupvo::CameraModelType;
using kuupvo::test::fisheye_camera;
using kuupvo::test::kitti_camera;
using kuupvo::vo::CameraModel;
using kuupvo::vo::PreprocessConfig;
using kuupvo::vo::Preprocessor;
using kuupvo::vo::UndistortConfig;

namespace {

/// A smooth, textured test image of the given size and colour count, the same in every run.
cv::Mat pattern(cv::Size size, int type) {
    cv::Mat image(size, type);
    cv::RNG rng(12345);
    rng.fill(image, cv::RNG::UNIFORM, cv::Scalar::all(0), cv::Scalar::all(256));
    cv::GaussianBlur(image, image, cv::Size(0, 0), 3);
    return image;
}

/// Soft blobs over the whole image: grey levels 0..255 in patches some 20 px wide.
cv::Mat blobs(cv::Size size) {
    cv::Mat image(size, CV_8UC1);
    for (int v = 0; v < size.height; ++v)
        for (int u = 0; u < size.width; ++u)
            image.at<std::uint8_t>(v, u) =
                cv::saturate_cast<std::uint8_t>(128 + 127 * std::sin(u / 7.0) * std::cos(v / 11.0));
    return image;
}

}  // namespace

TEST_CASE("preprocess: colour becomes grey, unchanged otherwise when nothing else is asked") {
    PreprocessConfig config;
    config.undistort = false;
    auto pre = Preprocessor::create(kitti_camera(), config, UndistortConfig{});
    REQUIRE(pre.ok());
    const cv::Mat colour = pattern({1226, 370}, CV_8UC3);
    cv::Mat out, expected;
    REQUIRE(pre->process(colour, out).ok());
    cv::cvtColor(colour, expected, cv::COLOR_BGR2GRAY);
    REQUIRE(out.type() == CV_8UC1);
    CHECK(cv::norm(out, expected, cv::NORM_INF) == 0);
    CHECK(pre->output_camera().calibration().fx == 707.0912);
}

TEST_CASE("preprocess: downscaling keeps projections consistent with the smaller image") {
    PreprocessConfig config;
    config.undistort = false;
    config.downscale = 2;
    const CameraModel camera = kitti_camera();
    auto pre = Preprocessor::create(camera, config, UndistortConfig{});
    REQUIRE(pre.ok());
    cv::Mat out;
    REQUIRE(pre->process(pattern({1226, 370}, CV_8UC1), out).ok());
    CHECK(out.cols == 613);
    CHECK(out.rows == 185);
    const CameraModel& small = pre->output_camera();
    CHECK(small.width() == 613);
    CHECK(small.height() == 185);
    const Eigen::Vector3d p(3, -1, 12);
    const auto full = camera.project(p), half = small.project(p);
    REQUIRE(full.has_value());
    REQUIRE(half.has_value());
    // Pixel centres at integers: x_half = (x_full + 0.5) / 2 - 0.5.
    CHECK(half->x() == doctest::Approx((full->x() + 0.5) / 2 - 0.5).epsilon(1e-12));
    CHECK(half->y() == doctest::Approx((full->y() + 0.5) / 2 - 0.5).epsilon(1e-12));
}

TEST_CASE("preprocess: undistortion and downscale happen in one remap into a smaller virtual pinhole") {
    PreprocessConfig config;
    config.undistort = true;
    config.downscale = 2;
    UndistortConfig undistort;
    undistort.width = 960;
    undistort.height = 540;
    undistort.horizontal_fov_deg = 120;
    auto pre = Preprocessor::create(fisheye_camera(), config, undistort);
    REQUIRE(pre.ok());
    cv::Mat out;
    REQUIRE(pre->process(pattern({1280, 720}, CV_8UC3), out).ok());
    CHECK(out.cols == 480);
    CHECK(out.rows == 270);
    const auto& pinhole = pre->output_camera().calibration();
    CHECK(pinhole.distortion.empty());
    // f = (960 / 2) / tan(60 degrees), halved.
    CHECK(pinhole.fx == doctest::Approx(480 / std::tan(60 * CV_PI / 180) / 2).epsilon(1e-12));
    CHECK(pinhole.cx == doctest::Approx(239.5).epsilon(1e-12));
}

TEST_CASE("preprocess: CLAHE lifts the contrast of a dark image") {
    PreprocessConfig config;
    config.undistort = false;
    config.clahe.enabled = true;
    auto pre = Preprocessor::create(kitti_camera(), config, UndistortConfig{});
    REQUIRE(pre.ok());
    cv::Mat dark;
    blobs({1226, 370}).convertTo(dark, CV_8U, 0.1, 5);  // grey levels 5..30
    cv::Mat out;
    REQUIRE(pre->process(dark, out).ok());
    cv::Scalar mean_in, std_in, mean_out, std_out;
    cv::meanStdDev(dark, mean_in, std_in);
    cv::meanStdDev(out, mean_out, std_out);
    CHECK(std_out[0] > 2.5 * std_in[0]);  // 2.8 times with the default clip limit of 2
}

TEST_CASE("preprocess: wrong images and configs are errors") {
    PreprocessConfig config;
    auto pre = Preprocessor::create(kitti_camera(), config, UndistortConfig{});
    REQUIRE(pre.ok());
    cv::Mat out;
    auto r = pre->process(cv::Mat(), out);
    REQUIRE_FALSE(r.ok());
    CHECK(r.message() == "preprocess: the image is empty");
    r = pre->process(cv::Mat(370, 1226, CV_16UC1, cv::Scalar(0)), out);
    REQUIRE_FALSE(r.ok());
    CHECK(r.message().find("preprocess: expected an 8-bit grey or BGR image") == 0);
    r = pre->process(cv::Mat(100, 100, CV_8UC1, cv::Scalar(0)), out);
    REQUIRE_FALSE(r.ok());
    CHECK(r.message() == "preprocess: image is 100x100 but the camera calibration is for 1226x370");

    auto bad = kuupvo::config::read(nlohmann::json::parse(R"({"downscale": 0.5, "clahe": {"tiles": 0}})"),
                                    PreprocessConfig{}, "vo.preprocess");
    REQUIRE_FALSE(bad.ok());
    CHECK(bad.message().find("vo.preprocess.downscale: 0.5 is not in [1.0, 8.0]") != std::string::npos);
    CHECK(bad.message().find("vo.preprocess.clahe.tiles: 0 is not in [1, 64]") != std::string::npos);
}
