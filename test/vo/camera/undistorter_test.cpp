#include <doctest/doctest.h>

#include <cmath>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "common/config/json_visitors.hpp"
#include "test/support/test_cameras.hpp"
#include "vo/camera/undistorter.hpp"

using kuupvo::CameraCalibration;
using kuupvo::CameraModelType;
using kuupvo::test::imx219_like_fisheye;
using kuupvo::vo::CameraModel;
using kuupvo::vo::UndistortConfig;
using kuupvo::vo::Undistorter;

namespace {

CameraCalibration euroc_radtan() {
    CameraCalibration c;
    c.model = CameraModelType::pinhole_radtan;
    c.width = 752;
    c.height = 480;
    c.fx = 458.654;
    c.fy = 457.296;
    c.cx = 367.215;
    c.cy = 248.375;
    c.distortion = {-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05};
    return c;
}

/// Renders the camera's image of the 3D line through `point` along `direction` (camera frame): a soft stripe,
/// brightest where a pixel's bearing lies in the plane through the camera centre and the line.
cv::Mat render_line(const CameraModel& camera, const Eigen::Vector3d& point, const Eigen::Vector3d& direction) {
    const Eigen::Vector3d normal = point.cross(direction).normalized();
    // The plane also holds the line's antipodal half; keep the half on the line's side of the camera.
    const Eigen::Vector3d towards_line = (point - point.dot(direction.normalized()) * direction.normalized());
    cv::Mat image(camera.height(), camera.width(), CV_8UC1, cv::Scalar(0));
    constexpr double kWidth = 0.004;  // [rad]
    for (int v = 0; v < image.rows; ++v) {
        for (int u = 0; u < image.cols; ++u) {
            const auto bearing = camera.unproject({u, v});
            if (!bearing || bearing->dot(towards_line) <= 0) continue;
            const double angle = std::asin(std::abs(bearing->dot(normal))) / kWidth;
            image.at<std::uint8_t>(v, u) = cv::saturate_cast<std::uint8_t>(255 * std::exp(-angle * angle));
        }
    }
    return image;
}

struct StripeCentre {
    double u, v;
};

/// Intensity-weighted centre row of the stripe in every column where it is bright enough.
std::vector<StripeCentre> stripe_centres(const cv::Mat& image) {
    std::vector<StripeCentre> centres;
    for (int u = 0; u < image.cols; ++u) {
        double sum = 0, weighted = 0, peak = 0;
        for (int v = 0; v < image.rows; ++v) {
            const double value = image.at<std::uint8_t>(v, u);
            sum += value;
            weighted += value * v;
            peak = std::max(peak, value);
        }
        if (peak > 128) centres.push_back({static_cast<double>(u), weighted / sum});
    }
    return centres;
}

/// Largest distance of the centres from their least-squares line v = a u + b [px].
double largest_deviation_from_a_line(const std::vector<StripeCentre>& centres) {
    double su = 0, sv = 0, suu = 0, suv = 0;
    for (const auto& c : centres) {
        su += c.u;
        sv += c.v;
        suu += c.u * c.u;
        suv += c.u * c.v;
    }
    const double n = static_cast<double>(centres.size());
    const double a = (n * suv - su * sv) / (n * suu - su * su);
    const double b = (sv - a * su) / n;
    double worst = 0;
    for (const auto& c : centres) worst = std::max(worst, std::abs(c.v - (a * c.u + b)) / std::sqrt(1 + a * a));
    return worst;
}

void check_line_comes_out_straight(const CameraCalibration& calibration, const UndistortConfig& config,
                                   double min_curvature_px) {
    auto camera = CameraModel::create(calibration);
    REQUIRE(camera.ok());
    auto undistorter = Undistorter::create(*camera, config);
    REQUIRE(undistorter.ok());
    // A rail on the ground, 0.8 m below the camera, running across the view and away from it.
    const Eigen::Vector3d point(0, 0.8, 2), direction(1, 0, 0.25);
    const cv::Mat distorted = render_line(*camera, point, direction);
    cv::Mat undistorted;
    REQUIRE(undistorter->apply(distorted, undistorted).ok());
    CHECK(undistorted.cols == undistorter->pinhole().width);
    CHECK(undistorted.rows == undistorter->pinhole().height);

    const auto curved = stripe_centres(distorted);
    const auto straight = stripe_centres(undistorted);
    REQUIRE(curved.size() > 100);
    REQUIRE(straight.size() > 100);
    // The lens bends the line; the virtual pinhole shows it straight and where its projection puts it.
    CHECK(largest_deviation_from_a_line(curved) > min_curvature_px);
    CHECK(largest_deviation_from_a_line(straight) < 0.3);
    const auto& pinhole = undistorter->pinhole_model();
    const auto a = pinhole.project(point), b = pinhole.project(point + 3 * direction);
    REQUIRE(a.has_value());
    REQUIRE(b.has_value());
    double worst = 0;
    for (const auto& c : straight) {
        const double v_expected = a->y() + (b->y() - a->y()) * (c.u - a->x()) / (b->x() - a->x());
        worst = std::max(worst, std::abs(c.v - v_expected));
    }
    CHECK(worst < 0.3);
}

}  // namespace

TEST_CASE("undistort: a straight 3D line seen through the fisheye comes out straight in the virtual pinhole") {
    UndistortConfig config;
    config.width = 960;
    config.height = 540;
    config.horizontal_fov_deg = 120;
    check_line_comes_out_straight(imx219_like_fisheye(), config, 20.0);
}

TEST_CASE("undistort: a straight 3D line seen through radial-tangential distortion comes out straight") {
    UndistortConfig config;  // camera size and focal lengths
    check_line_comes_out_straight(euroc_radtan(), config, 3.0);
}

TEST_CASE("undistort: the virtual pinhole's intrinsics follow the config") {
    auto camera = CameraModel::create(imx219_like_fisheye());
    REQUIRE(camera.ok());
    UndistortConfig config;
    config.width = 800;
    config.height = 600;
    config.horizontal_fov_deg = 90;
    auto by_fov = Undistorter::create(*camera, config);
    REQUIRE(by_fov.ok());
    CHECK(by_fov->pinhole().fx == doctest::Approx(400).epsilon(1e-12));
    CHECK(by_fov->pinhole().fy == doctest::Approx(400).epsilon(1e-12));
    CHECK(by_fov->pinhole().cx == 399.5);
    CHECK(by_fov->pinhole().cy == 299.5);
    CHECK(by_fov->pinhole().distortion.empty());

    config.focal_px = 250;
    auto by_focal = Undistorter::create(*camera, config);
    REQUIRE(by_focal.ok());
    CHECK(by_focal->pinhole().fx == 250);

    auto kept = Undistorter::create(*camera, UndistortConfig{});
    REQUIRE(kept.ok());
    CHECK(kept->pinhole().width == 1280);
    CHECK(kept->pinhole().fx == 460);
    CHECK(kept->pinhole().fy == 461);

    // The optical axis lands on the camera's principal point.
    const cv::Mat centre_dot = [&] {
        cv::Mat image(720, 1280, CV_8UC1, cv::Scalar(0));
        image.at<std::uint8_t>(358, 641) = 200;  // the principal point (641.5, 358.25) lies between pixels
        return image;
    }();
    cv::Mat out;
    REQUIRE(by_fov->apply(centre_dot, out).ok());
    double peak = 0;
    cv::Point at;
    cv::minMaxLoc(out, nullptr, &peak, nullptr, &at);
    CHECK(std::abs(at.x - 399.5) <= 1.0);
    CHECK(std::abs(at.y - 299.5) <= 1.0);
}

TEST_CASE("undistort: a camera without distortion is shifted to the centred principal point as cv::remap would") {
    // KITTI's rectified images: only the principal point moves, by a fraction of a pixel or by whole pixels, either
    // way, into an output of the camera's size or a smaller one.
    struct Case {
        double cx, cy;
        int width, height;
    };
    const Case cases[] = {{601.8873, 183.1104, 0, 0},  // config/kitti.json: -10.6, -1.4 px
                          {630.3, 190.7, 0, 0},        // +10.3, +3.2
                          {625.5, 184.5, 0, 0},        // +5 whole pixels, 0
                          {612.5, 180.0, 0, 0},        // 0, -4.5
                          {601.8873, 183.1104, 1000, 300}};
    cv::Mat image(370, 1226, CV_8UC1);
    cv::RNG(7).fill(image, cv::RNG::UNIFORM, 0, 256);
    for (const Case& c : cases) {
        CAPTURE(c.cx);
        CAPTURE(c.width);
        CameraCalibration calibration;
        calibration.model = CameraModelType::pinhole_radtan;
        calibration.width = 1226;
        calibration.height = 370;
        calibration.fx = calibration.fy = 707.0912;
        calibration.cx = c.cx;
        calibration.cy = c.cy;
        auto camera = CameraModel::create(calibration);
        REQUIRE(camera.ok());
        UndistortConfig config;
        config.width = c.width;
        config.height = c.height;
        auto undistorter = Undistorter::create(*camera, config);
        REQUIRE(undistorter.ok());
        CHECK(undistorter->resamples_by_shift());
        cv::Mat shifted;
        REQUIRE(undistorter->apply(image, shifted).ok());

        const auto& pinhole = undistorter->pinhole();
        cv::Mat map(pinhole.height, pinhole.width, CV_32FC2);
        for (int v = 0; v < map.rows; ++v)
            for (int u = 0; u < map.cols; ++u) {
                const auto x = static_cast<float>(u + c.cx - pinhole.cx);
                const auto y = static_cast<float>(v + c.cy - pinhole.cy);
                const bool inside = x >= 0 && y >= 0 && x <= 1225 && y <= 369;
                map.at<cv::Vec2f>(v, u) = inside ? cv::Vec2f(x, y) : cv::Vec2f(-1, -1);
            }
        cv::Mat remapped;
        cv::remap(image, remapped, map, cv::noArray(), cv::INTER_LINEAR, cv::BORDER_CONSTANT, cv::Scalar::all(0));
        REQUIRE(shifted.size() == remapped.size());
        CHECK(cv::countNonZero(shifted != remapped) == 0);
    }

    auto distorted = CameraModel::create(euroc_radtan());
    REQUIRE(distorted.ok());
    auto undistorter = Undistorter::create(*distorted, UndistortConfig{});
    REQUIRE(undistorter.ok());
    CHECK_FALSE(undistorter->resamples_by_shift());
}

TEST_CASE("undistort: wrong image sizes and configs are errors") {
    auto camera = CameraModel::create(euroc_radtan());
    REQUIRE(camera.ok());
    auto undistorter = Undistorter::create(*camera, UndistortConfig{});
    REQUIRE(undistorter.ok());
    cv::Mat out;
    const auto wrong = undistorter->apply(cv::Mat(100, 100, CV_8UC1, cv::Scalar(0)), out);
    REQUIRE_FALSE(wrong.ok());
    CHECK(wrong.message() == "undistort: image is 100x100 but the camera calibration is for 752x480");

    auto bad = kuupvo::config::read(nlohmann::json::parse(R"({"horizontal_fov_deg": 0.5, "width": -2})"),
                                    UndistortConfig{}, "vo.undistort");
    REQUIRE_FALSE(bad.ok());
    CHECK(bad.message().find("vo.undistort.width: -2 is not in [0, 16384]") != std::string::npos);
    CHECK(bad.message().find("vo.undistort.horizontal_fov_deg: must be 0") != std::string::npos);
    auto fov_too_wide = kuupvo::config::read(nlohmann::json::parse(R"({"horizontal_fov_deg": 175})"), UndistortConfig{},
                                             "vo.undistort");
    CHECK_FALSE(fov_too_wide.ok());
}
