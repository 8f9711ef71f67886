#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <Eigen/Dense>
#include <opencv2/features2d.hpp>
#include <opencv2/imgcodecs.hpp>

#include "common/config/json_visitors.hpp"
#include "common/trajectory/trajectory_io.hpp"
#include "test/support/data.hpp"
#include "test/tools/synth/synth_test_support.hpp"
#include "tools/synth/sequence.hpp"

using namespace kuupvo;
using namespace kuupvo::synth;
using kuupvo::synth::test::small_scene;

namespace {

std::unique_ptr<Sequence> make_sequence(const SynthParams& params) {
    auto sequence = Sequence::create(params);
    REQUIRE_MESSAGE(sequence.ok(), (sequence.ok() ? "" : sequence.message()));
    return std::move(sequence).value();
}

std::vector<std::string> lines_of(const std::string& file) {
    std::ifstream in(file);
    std::vector<std::string> lines;
    for (std::string line; std::getline(in, line);) lines.push_back(line);
    return lines;
}

std::vector<Pose> read_poses(const std::string& folder) {
    auto trajectory = read_kitti(folder + "/poses.txt", folder + "/times.txt");
    REQUIRE_MESSAGE(trajectory.ok(), (trajectory.ok() ? "" : trajectory.message()));
    return trajectory->poses;
}

std::string bytes_of(const std::string& file) {
    std::ifstream in(file, std::ios::binary);
    std::ostringstream out;
    out << in.rdbuf();
    return out.str();
}

vo::CameraModel read_camera(const std::string& folder) {
    auto document = config::parse_file(folder + "/camera.json");
    REQUIRE(document.ok());
    REQUIRE(document->is_object());
    REQUIRE(document->size() == 1);
    auto calibration = config::read(document->at("camera"), CameraCalibration{}, "camera");
    REQUIRE_MESSAGE(calibration.ok(), (calibration.ok() ? "" : calibration.message()));
    auto model = vo::CameraModel::create(*calibration);
    REQUIRE(model.ok());
    return *model;
}

}  // namespace

TEST_CASE("synth sequence: the output folder has the replay layout") {
    kuupvo::test::TempDir dir;
    SynthParams params = small_scene(96, 64, 4, 20);
    params.trajectory.type = TrajectoryType::straight;
    auto sequence = make_sequence(params);
    REQUIRE(write_sequence(*sequence, dir.path()).ok());

    for (int k = 0; k < 4; ++k) {
        const cv::Mat image =
            cv::imread(dir.path() + "/image_0/00000" + std::to_string(k) + ".png", cv::IMREAD_UNCHANGED);
        REQUIRE(!image.empty());
        CHECK(image.type() == CV_8UC1);
        CHECK(image.cols == 96);
        CHECK(image.rows == 64);
    }
    const auto times = lines_of(dir.file("times.txt"));
    REQUIRE(times.size() == 4);
    CHECK(std::stod(times[3]) == doctest::Approx(0.15));

    const auto poses = read_poses(dir.path());
    REQUIRE(poses.size() == 4);
    // Straight ahead at 0.2 m/s along world +x: 1 cm a frame.
    CHECK((poses[3].translation() - poses[0].translation()).norm() == doctest::Approx(0.03).epsilon(0.02));
    CHECK(poses[3].translation().x() - poses[0].translation().x() == doctest::Approx(0.03).epsilon(0.02));
    // The camera looks forward (its z axis) along +x, pitched down by the mount's 15 degrees.
    const Eigen::Vector3d optical_axis = poses[0].rotation_matrix().col(2);
    CHECK(std::asin(-optical_axis.z()) * 180 / 3.14159265358979 == doctest::Approx(15).epsilon(0.2));
    CHECK(optical_axis.x() > 0.9);

    const auto tum = lines_of(dir.file("groundtruth.txt"));
    REQUIRE(tum.size() == 5);  // a header comment and one line per frame
    CHECK(tum[0][0] == '#');
    std::istringstream last(tum[4]);
    double t, x, y, z, qx, qy, qz, qw;
    last >> t >> x >> y >> z >> qx >> qy >> qz >> qw;
    CHECK(t == doctest::Approx(0.15));
    CHECK(x == doctest::Approx(poses[3].translation().x()).epsilon(1e-9));
    CHECK(std::abs(Eigen::Quaterniond(qw, qx, qy, qz).angularDistance(poses[3].rotation())) < 1e-9);

    const vo::CameraModel camera = read_camera(dir.path());
    CHECK(camera.calibration().model == CameraModelType::kannala_brandt);
    CHECK(camera.width() == 96);

    auto params_document = config::parse_file(dir.file("params.json"));
    REQUIRE(params_document.ok());
    auto read_back = config::read(*params_document, SynthParams{});
    REQUIRE(read_back.ok());
    CHECK(config::write(*read_back) == config::write(params));

    const auto wheel = lines_of(dir.file("wheel_odometry.txt"));
    REQUIRE(wheel.size() == 5);
    CHECK(wheel[0][0] == '#');
    std::istringstream wheel_last(wheel[4]);
    double wheel_t, wheel_distance;
    wheel_last >> wheel_t >> wheel_distance;
    CHECK(wheel_t == doctest::Approx(0.15));
    CHECK(wheel_distance == doctest::Approx(0.03).epsilon(0.15));  // 3 cm with 2 % bias and slip noise
}

TEST_CASE("synth sequence: the same parameters and seed give byte-identical images") {
    kuupvo::test::TempDir a, b, c;
    SynthParams params = small_scene(80, 48, 2, 20);
    params.trajectory.type = TrajectoryType::random;
    params.sensor.motion_blur_samples = 2;
    auto first = make_sequence(params);
    auto second = make_sequence(params);
    REQUIRE(write_sequence(*first, a.path()).ok());
    REQUIRE(write_sequence(*second, b.path()).ok());
    params.seed += 1;
    auto other = make_sequence(params);
    REQUIRE(write_sequence(*other, c.path()).ok());
    for (const char* file : {"image_0/000000.png", "image_0/000001.png", "poses.txt", "wheel_odometry.txt"}) {
        CAPTURE(file);
        CHECK(bytes_of(a.path() + "/" + file) == bytes_of(b.path() + "/" + file));
    }
    CHECK(bytes_of(a.path() + "/image_0/000001.png") != bytes_of(c.path() + "/image_0/000001.png"));
}

TEST_CASE("synth sequence: a terrain point reprojects through poses.txt and camera.json onto where it is rendered") {
    for (const auto model : {CameraModelType::kannala_brandt, CameraModelType::pinhole_radtan}) {
        CAPTURE(name_of(model, kCameraModelNames));
        kuupvo::test::TempDir dir;
        // Drive 0.3 m, then turn on the spot: both translation and pure rotation between the frames compared.
        SynthParams params = small_scene(240, 160, 40, 10);
        params.camera.model = model;
        params.camera.fov_deg = model == CameraModelType::kannala_brandt ? 160 : 90;
        params.trajectory.side_m = 0.3;
        params.sensor.noise_sigma = 0;
        auto sequence = make_sequence(params);
        REQUIRE(write_sequence(*sequence, dir.path()).ok());
        const auto poses = read_poses(dir.path());
        REQUIRE(poses.size() == 40);
        const vo::CameraModel camera = read_camera(dir.path());
        const int w = camera.width(), h = camera.height();

        std::vector<double> errors;
        for (const auto& [k, j] : std::vector<std::pair<int, int>>{{0, 10}, {2, 14}, {20, 30}, {25, 39}}) {
            std::vector<Eigen::Vector3d> points_k, points_j;
            const cv::Mat image = sequence->render(k, &points_k);
            sequence->render(j, &points_j);
            auto point_j = [&](int u, int v) { return points_j[static_cast<std::size_t>(v) * w + u]; };
            const Pose T_c_w = poses[static_cast<std::size_t>(j)].inverse();
            for (int v = 2; v < h - 2; v += 5) {
                for (int u = 2; u < w - 2; u += 5) {
                    // Textured points only: where the rendered image has contrast.
                    const int gradient = std::abs(image.at<std::uint8_t>(v, u + 1) - image.at<std::uint8_t>(v, u - 1)) +
                                         std::abs(image.at<std::uint8_t>(v + 1, u) - image.at<std::uint8_t>(v - 1, u));
                    const Eigen::Vector3d X = points_k[static_cast<std::size_t>(v) * w + u];
                    if (gradient < 12 || std::isnan(X.x())) continue;
                    const Eigen::Vector3d p_c = T_c_w * X;
                    const auto uv = camera.project(p_c);
                    if (!uv || uv->x() < 2 || uv->y() < 2 || uv->x() > w - 3 || uv->y() > h - 3) continue;
                    const int pu = static_cast<int>(std::lround(uv->x())), pv = static_cast<int>(std::lround(uv->y()));
                    const Eigen::Vector3d P = point_j(pu, pv), Pu = point_j(pu + 1, pv), Pv = point_j(pu, pv + 1);
                    if (std::isnan(P.x()) || std::isnan(Pu.x()) || std::isnan(Pv.x())) continue;
                    // Occluded in frame j, or on a depth edge: not the same surface around the pixel.
                    const double range = p_c.norm();
                    if ((P - X).norm() > 0.02 * range || (Pu - P).norm() > 0.02 * range ||
                        (Pv - P).norm() > 0.02 * range)
                        continue;
                    // Where X lies in frame j's rendering: invert the pixel -> ground map linearly around the pixel.
                    Eigen::Matrix<double, 3, 2> jacobian;
                    jacobian << Pu - P, Pv - P;
                    const Eigen::Vector2d step = jacobian.colPivHouseholderQr().solve(X - P);
                    const Eigen::Vector2d rendered_at = Eigen::Vector2d(pu, pv) + step;
                    errors.push_back((rendered_at - *uv).norm());
                }
            }
        }
        REQUIRE(errors.size() > 150);
        std::sort(errors.begin(), errors.end());
        const double median = errors[errors.size() / 2], p99 = errors[errors.size() * 99 / 100];
        MESSAGE("points ", errors.size(), ", median ", median, " px, 99% ", p99, " px, max ", errors.back(), " px");
        CHECK(median < 0.05);
        CHECK(p99 < 0.5);
    }
}

TEST_CASE("synth sequence: every trajectory gives corners spread over the image in both lighting modes") {
    for (const auto mode : {LightingMode::sun, LightingMode::ceiling}) {
        std::size_t fewest = 1000000;
        for (const auto& entry : kTrajectoryTypeNames) {
            CAPTURE(entry.name);
            CAPTURE(name_of(mode, kLightingModeNames));
            // Three frames 2.5 s apart cover drives and turns.
            SynthParams params = small_scene(640, 360, 3, 0.4);
            params.trajectory.type = entry.value;
            params.lighting.mode = mode;
            auto sequence = make_sequence(params);
            auto detector = cv::FastFeatureDetector::create(20);
            for (int k = 0; k < params.frames; ++k) {
                CAPTURE(k);
                const cv::Mat image = sequence->render(k);
                std::vector<cv::KeyPoint> corners;
                detector->detect(image, corners);
                // A 4 x 4 grid over the image: each cell of the bottom half (all ground) must hold corners.
                int cells[4][4] = {};
                for (const auto& c : corners)
                    ++cells[std::min(3, int(c.pt.y * 4 / 360))][std::min(3, int(c.pt.x * 4 / 640))];
                int ground_cells = 0;
                for (int r = 2; r < 4; ++r)
                    for (int col = 0; col < 4; ++col) ground_cells += cells[r][col] >= 10;
                fewest = std::min(fewest, corners.size());
                CHECK(corners.size() >= 300);
                CHECK(ground_cells == 8);
            }
        }
        MESSAGE(name_of(mode, kLightingModeNames), ": at least ", fewest, " FAST corners in every frame");
    }
}

TEST_CASE("synth sequence: a low sun casts shadows, the ceiling lights do not") {
    auto dark_ground_fraction = [](LightingMode mode, double elevation) {
        SynthParams params = small_scene(240, 135, 1, 20);
        params.lighting.mode = mode;
        params.lighting.sun_elevation_deg = elevation;
        params.lighting.sun_azimuth_deg = 90;  // to the left of the rover's first heading (+x): shadows across the view
        params.sensor.noise_sigma = 0;
        auto sequence = make_sequence(params);
        std::vector<Eigen::Vector3d> points;
        const cv::Mat image = sequence->render(0, &points);
        int ground = 0, dark = 0;
        for (int v = 0; v < image.rows; ++v) {
            for (int u = 0; u < image.cols; ++u) {
                if (std::isnan(points[static_cast<std::size_t>(v) * image.cols + u].x())) continue;
                ++ground;
                dark += image.at<std::uint8_t>(v, u) < 8;
            }
        }
        REQUIRE(ground > image.rows * image.cols / 3);
        return static_cast<double>(dark) / ground;
    };
    const double low_sun = dark_ground_fraction(LightingMode::sun, 5);
    const double high_sun = dark_ground_fraction(LightingMode::sun, 60);
    const double ceiling = dark_ground_fraction(LightingMode::ceiling, 10);
    MESSAGE("dark ground: sun at 5 deg ", low_sun, ", at 60 deg ", high_sun, ", ceiling lights ", ceiling);
    CHECK(low_sun > 0.005);
    CHECK(low_sun > 5 * high_sun);
    CHECK(ceiling < 0.001);
}

TEST_CASE("synth terrain: the lower the sun, the more of the ground lies in cast shadow") {
    auto shadowed_fraction = [](double elevation) {
        LightingParams lighting;
        lighting.sun_elevation_deg = elevation;
        TerrainParams terrain;
        terrain.size_m = 30;
        auto t = Terrain::generate(terrain, lighting, 3, {});
        REQUIRE(t.ok());
        int shadowed = 0, all = 0;
        for (double y = -14; y <= 14; y += 0.05) {
            for (double x = -14; x <= 14; x += 0.05, ++all) shadowed += t->sun_visibility(x, y) < 0.5f;
        }
        return static_cast<double>(shadowed) / all;
    };
    const double at5 = shadowed_fraction(5), at15 = shadowed_fraction(15), at60 = shadowed_fraction(60);
    MESSAGE("ground in cast shadow: sun at 5 deg ", at5, ", 15 deg ", at15, ", 60 deg ", at60);
    CHECK(at5 > 0.05);
    CHECK(at5 > 2 * at15);
    CHECK(at60 < 0.002);
}

TEST_CASE("synth sequence: a drive off the terrain and a bad lens are refused with the reason") {
    SynthParams params = small_scene(64, 48, 2000, 20);
    params.trajectory.type = TrajectoryType::straight;  // 20 m on a 30 m terrain
    auto off_edge = Sequence::create(params);
    REQUIRE(!off_edge.ok());
    CHECK(off_edge.message().find("trajectory: the drive reaches") == 0);
    CHECK(off_edge.message().find("terrain.size_m") != std::string::npos);

    params = small_scene(64, 48, 2, 20);
    params.camera.distortion = {0.1, 0.2};
    auto bad_lens = Sequence::create(params);
    REQUIRE(!bad_lens.ok());
    CHECK(bad_lens.message().find("camera:") == 0);
}
