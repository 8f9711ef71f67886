#include <doctest/doctest.h>

#include <cmath>
#include <random>
#include <vector>

#include <opencv2/calib3d.hpp>

#include "vo/camera/camera_model.hpp"

using kuupvo::CameraCalibration;
using kuupvo::CameraModelType;
using kuupvo::vo::CameraModel;
using kuupvo::vo::KannalaBrandt;
using kuupvo::vo::PinholeRadtan;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegree = kPi / 180.0;

CameraCalibration calibration(CameraModelType model, int width, int height, double fx, double fy, double cx, double cy,
                              std::vector<double> distortion) {
    CameraCalibration c;
    c.model = model;
    c.width = width;
    c.height = height;
    c.fx = fx;
    c.fy = fy;
    c.cx = cx;
    c.cy = cy;
    c.distortion = std::move(distortion);
    return c;
}

// Calibrations each lens model is checked with, as Basalt's typed tests do: the same checks for every model.
template <class Lens>
std::vector<CameraCalibration> example_calibrations();

template <>
std::vector<CameraCalibration> example_calibrations<PinholeRadtan>() {
    return {
        // KITTI odometry, rectified: no distortion.
        calibration(CameraModelType::pinhole_radtan, 1226, 370, 707.0912, 707.0912, 601.8873, 183.1104, {}),
        // EuRoC MAV cam0: strong barrel distortion, k1 k2 p1 p2.
        calibration(CameraModelType::pinhole_radtan, 752, 480, 458.654, 457.296, 367.215, 248.375,
                    {-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05}),
        // A five-coefficient calibration whose k3 makes the radial distortion fold back beyond the image.
        calibration(CameraModelType::pinhole_radtan, 640, 480, 500, 505, 322, 241, {-0.2, 0.05, -0.001, 0.0005, -0.01}),
    };
}

template <>
std::vector<CameraCalibration> example_calibrations<KannalaBrandt>() {
    return {
        // An IMX219-160-like lens: 160 degrees across 1280 px, some distortion.
        calibration(CameraModelType::kannala_brandt, 1280, 720, 460, 461, 641.5, 358.25,
                    {0.02, -0.005, 0.001, -0.0001}),
        // EuRoC-like equidistant calibration of a 752x480 camera.
        calibration(CameraModelType::kannala_brandt, 752, 480, 350, 350, 376, 240, {-0.01, 0.003, -0.002, 0.0003}),
        // Pure equidistant: no distortion coefficients at all.
        calibration(CameraModelType::kannala_brandt, 1280, 720, 400, 400, 639.5, 359.5, {}),
    };
}

/// Pixels on a grid over the whole image, edges and corners included.
std::vector<Eigen::Vector2d> image_grid(int width, int height, int step) {
    std::vector<Eigen::Vector2d> pixels;
    for (int v = 0;; v = std::min(v + step, height - 1)) {
        for (int u = 0;; u = std::min(u + step, width - 1)) {
            pixels.emplace_back(u, v);
            if (u == width - 1) break;
        }
        if (v == height - 1) break;
    }
    return pixels;
}

Eigen::Vector3d bearing_at(double theta, double phi) {
    return {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
}

}  // namespace

TEST_CASE_TEMPLATE("camera: project(unproject(pixel)) returns the pixel over the whole image", Lens, PinholeRadtan,
                   KannalaBrandt) {
    for (const auto& c : example_calibrations<Lens>()) {
        CAPTURE(c.fx);
        auto lens = Lens::create(c);
        REQUIRE(lens.ok());
        double worst = 0, worst_norm = 0;
        int failed = 0;
        for (const auto& uv : image_grid(c.width, c.height, 7)) {
            const auto bearing = lens->unproject(uv);
            if (!bearing) {
                ++failed;
                continue;
            }
            worst_norm = std::max(worst_norm, std::abs(bearing->norm() - 1));
            const auto back = lens->project(*bearing * 3.7);
            if (!back) {
                ++failed;
                continue;
            }
            worst = std::max(worst, (*back - uv).norm());
        }
        CHECK(failed == 0);
        CHECK(worst < 1e-6);
        CHECK(worst_norm < 1e-12);
    }
}

TEST_CASE_TEMPLATE("camera: unproject(project(point)) returns the bearing over the full valid field of view", Lens,
                   PinholeRadtan, KannalaBrandt) {
    for (const auto& c : example_calibrations<Lens>()) {
        CAPTURE(c.fx);
        auto lens = Lens::create(c);
        REQUIRE(lens.ok());
        const double max_angle = lens->max_angle();
        double worst = 0;
        int failed = 0;
        for (int i = 0; i <= 200; ++i) {
            const double theta = 0.9999 * max_angle * i / 200;
            for (int j = 0; j < 36; ++j) {
                const Eigen::Vector3d bearing = bearing_at(theta, 2 * kPi * j / 36);
                const auto uv = lens->project(bearing * 2.5);
                const auto back = uv ? lens->unproject(*uv) : std::nullopt;
                if (!back) {
                    ++failed;
                    continue;
                }
                worst = std::max(worst, (*back - bearing).norm());
            }
        }
        CHECK(failed == 0);
        CHECK(worst < 1e-9);
        // Just past the valid field of view, projection refuses (a fisheye may be valid all the way round).
        if (max_angle < 0.999 * kPi) CHECK_FALSE(lens->project(bearing_at(max_angle * 1.001, 0.3)).has_value());
    }
}

TEST_CASE("camera: the fisheye's valid field of view reaches 80 degrees off axis for a 160 degree lens") {
    const auto c = example_calibrations<KannalaBrandt>().front();
    auto model = CameraModel::create(c);
    REQUIRE(model.ok());
    CHECK(model->max_angle() >= 80 * kDegree);
    const auto uv = model->project(bearing_at(80 * kDegree, 0));
    REQUIRE(uv.has_value());
    // theta_d of 80 degrees with these coefficients, times fx, right of the principal point.
    const double t = 80 * kDegree;
    const double theta_d =
        t * (1 + 0.02 * t * t - 0.005 * std::pow(t, 4) + 0.001 * std::pow(t, 6) - 0.0001 * std::pow(t, 8));
    CHECK(uv->x() == doctest::Approx(641.5 + 460 * theta_d).epsilon(1e-12));
    CHECK(uv->y() == doctest::Approx(358.25).epsilon(1e-12));
}

TEST_CASE("camera: points behind the camera and pixels beyond the image circle have no projection") {
    auto pinhole = CameraModel::create(example_calibrations<PinholeRadtan>()[1]);
    REQUIRE(pinhole.ok());
    CHECK_FALSE(pinhole->project({0.1, 0.2, -1}).has_value());
    CHECK_FALSE(pinhole->project({0, 0, 0}).has_value());
    CHECK(pinhole->project({0, 0, 1}).has_value());

    auto fisheye = CameraModel::create(example_calibrations<KannalaBrandt>()[0]);
    REQUIRE(fisheye.ok());
    CHECK_FALSE(fisheye->project({0, 0, 0}).has_value());
    const auto centre = fisheye->unproject({641.5, 358.25});
    REQUIRE(centre.has_value());
    CHECK((*centre - Eigen::Vector3d(0, 0, 1)).norm() < 1e-12);
    // Ten focal lengths off centre is theta_d = 10 rad: beyond any angle this lens reaches.
    CHECK_FALSE(fisheye->unproject({641.5 + 4600, 358.25}).has_value());
}

TEST_CASE("camera: pinhole_radtan agrees with cv::projectPoints to 1e-6 px on random points") {
    std::mt19937 rng(7);
    for (const auto& c : example_calibrations<PinholeRadtan>()) {
        auto model = CameraModel::create(c);
        REQUIRE(model.ok());
        std::uniform_real_distribution<double> angle(0, std::min(model->max_angle(), 70 * kDegree));
        std::uniform_real_distribution<double> azimuth(0, 2 * kPi), depth(0.5, 50);
        std::vector<cv::Point3d> points;
        for (int i = 0; i < 500; ++i) {
            const Eigen::Vector3d p = bearing_at(angle(rng), azimuth(rng)) * depth(rng);
            points.emplace_back(p.x(), p.y(), p.z());
        }
        const cv::Matx33d K(c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1);
        std::vector<cv::Point2d> expected;
        cv::projectPoints(points, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, c.distortion, expected);
        double worst = 0;
        for (std::size_t i = 0; i < points.size(); ++i) {
            const auto uv = model->project({points[i].x, points[i].y, points[i].z});
            REQUIRE(uv.has_value());
            worst = std::max(worst, std::hypot(uv->x() - expected[i].x, uv->y() - expected[i].y));
        }
        CHECK(worst < 1e-6);
    }
}

TEST_CASE("camera: kannala_brandt agrees with cv::fisheye::projectPoints to 1e-6 px on random points") {
    std::mt19937 rng(11);
    for (const auto& c : example_calibrations<KannalaBrandt>()) {
        auto model = CameraModel::create(c);
        REQUIRE(model.ok());
        // cv::fisheye works through x/z, so it stops short of 90 degrees.
        std::uniform_real_distribution<double> angle(0, std::min(model->max_angle(), 89 * kDegree));
        std::uniform_real_distribution<double> azimuth(0, 2 * kPi), depth(0.5, 50);
        std::vector<cv::Point3d> points;
        for (int i = 0; i < 500; ++i) {
            const Eigen::Vector3d p = bearing_at(angle(rng), azimuth(rng)) * depth(rng);
            points.emplace_back(p.x(), p.y(), p.z());
        }
        const cv::Matx33d K(c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1);
        std::vector<double> D = c.distortion;
        D.resize(4, 0.0);
        std::vector<cv::Point2d> expected;
        cv::fisheye::projectPoints(points, expected, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K, D);
        double worst = 0;
        for (std::size_t i = 0; i < points.size(); ++i) {
            const auto uv = model->project({points[i].x, points[i].y, points[i].z});
            REQUIRE(uv.has_value());
            worst = std::max(worst, std::hypot(uv->x() - expected[i].x, uv->y() - expected[i].y));
        }
        CHECK(worst < 1e-6);
    }
}

TEST_CASE("camera: bad calibrations are errors that say what is wrong") {
    auto base = example_calibrations<PinholeRadtan>()[1];

    auto zero_focal = base;
    zero_focal.fx = 0;
    auto r = CameraModel::create(zero_focal);
    REQUIRE_FALSE(r.ok());
    CHECK(r.message().find("focal lengths must be positive") != std::string::npos);

    auto negative_focal = base;
    negative_focal.fy = -3;
    CHECK_FALSE(CameraModel::create(negative_focal).ok());

    auto three_coefficients = base;
    three_coefficients.distortion = {0.1, 0.01, 0.0};
    r = CameraModel::create(three_coefficients);
    REQUIRE_FALSE(r.ok());
    CHECK(r.message() ==
          "camera calibration: pinhole_radtan got 3 distortion coefficients; it takes 0, 4 (k1 k2 p1 "
          "p2) or 5 (k1 k2 p1 p2 k3)");

    auto fisheye_five = example_calibrations<KannalaBrandt>()[0];
    fisheye_five.distortion.push_back(0.0);
    r = CameraModel::create(fisheye_five);
    REQUIRE_FALSE(r.ok());
    CHECK(r.message() ==
          "camera calibration: kannala_brandt got 5 distortion coefficients; it takes 0 or 4 (k1 k2 "
          "k3 k4)");

    auto not_finite = base;
    not_finite.distortion[0] = std::nan("");
    CHECK_FALSE(CameraModel::create(not_finite).ok());

    auto no_pixels = base;
    no_pixels.width = 0;
    CHECK_FALSE(CameraModel::create(no_pixels).ok());

    // k1 = -0.5 folds theta_d back at 47 degrees, well inside a 1280 px wide image at fx = 460.
    auto folding = example_calibrations<KannalaBrandt>()[0];
    folding.distortion = {-0.5, 0, 0, 0};
    r = CameraModel::create(folding);
    REQUIRE_FALSE(r.ok());
    CHECK(r.message().find("outside the valid field of view") != std::string::npos);
    auto folding_lens = KannalaBrandt::create(folding);
    REQUIRE(folding_lens.ok());
    CHECK(folding_lens->max_angle() == doctest::Approx(std::sqrt(1.0 / 1.5)).epsilon(1e-9));
}

TEST_CASE("camera: the model keeps its calibration and picks the lens by the model type") {
    const auto c = example_calibrations<KannalaBrandt>()[0];
    auto model = CameraModel::create(c);
    REQUIRE(model.ok());
    CHECK(model->width() == 1280);
    CHECK(model->height() == 720);
    CHECK(model->calibration().fx == 460);
    CHECK(std::holds_alternative<KannalaBrandt>(model->lens()));
    auto pinhole = CameraModel::create(example_calibrations<PinholeRadtan>()[0]);
    REQUIRE(pinhole.ok());
    CHECK(std::holds_alternative<PinholeRadtan>(pinhole->lens()));
}

TEST_CASE("camera: pinhole_radtan's valid field of view ends where its radial distortion folds back") {
    // r (1 - 0.2 r^2) has its maximum at r = sqrt(1 / 0.6).
    auto c = example_calibrations<PinholeRadtan>()[2];
    c.distortion = {-0.2, 0, 0, 0};
    auto model = CameraModel::create(c);
    REQUIRE(model.ok());
    CHECK(std::tan(model->max_angle()) == doctest::Approx(std::sqrt(1 / 0.6)).epsilon(1e-9));
    CHECK(model->project({1.28, 0, 1}).has_value());
    CHECK_FALSE(model->project({1.30, 0, 1}).has_value());
    // Without distortion a pinhole is valid to the cap of 80 degrees off axis.
    auto ideal = CameraModel::create(example_calibrations<PinholeRadtan>()[0]);
    REQUIRE(ideal.ok());
    CHECK(ideal->max_angle() == doctest::Approx(80 * kDegree).epsilon(1e-12));
}
