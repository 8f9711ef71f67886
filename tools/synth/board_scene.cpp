#include "tools/synth/board_scene.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <Eigen/Geometry>

#include "common/log.hpp"
#include "common/text_file.hpp"
#include "tools/synth/pixel_rays.hpp"
#include "tools/synth/random.hpp"

namespace kuupvo::synth {
namespace {

constexpr double kDegree = 3.14159265358979323846 / 180.0;
constexpr std::uint64_t kBoardPoseStream = 8;
/// Texels per square of the print: square edges fall on texel edges, so nearest-texel lookup draws them exactly;
/// the markers only need to be legible.
constexpr int kPrintPixelsPerSquare = 64;
/// Samples per pixel along each axis, averaged: the antialiasing that puts edges at sub-pixel positions.
constexpr int kSupersampling = 4;
/// Radiance of the print's black and white.
constexpr float kInkRadiance = 0.05f, kPaperRadiance = 0.9f;
/// Views drawn at random before giving up on one that fits.
constexpr int kPoseTries = 2000;
/// Points per edge of the print checked against the image (edges bend through a fisheye).
constexpr int kOutlineSamples = 32;
/// A view must keep the print this far inside the image [px], so the detector sees its white margin.
constexpr double kImageMargin_px = 2;

}  // namespace

Result<std::unique_ptr<BoardScene>> BoardScene::create(const SynthParams& params) {
    auto camera = vo::CameraModel::create(calibration_of(params.camera));
    if (!camera) return make_error("camera: " + camera.message());
    auto board = vo::CalibrationBoard::create(params.board.pattern);
    if (!board) return board.error();
    std::unique_ptr<BoardScene> scene(new BoardScene(params, std::move(camera).value(), std::move(board).value()));
    if (auto placed = scene->place_views(); !placed) return placed.error();
    return scene;
}

BoardScene::BoardScene(const SynthParams& params, vo::CameraModel camera, vo::CalibrationBoard board)
    : params_(params),
      camera_(std::move(camera)),
      board_(std::move(board)),
      print_(board_.image(kPrintPixelsPerSquare)),
      bearings_(pixel_bearings(camera_)),
      sensor_(params.sensor, static_cast<std::uint64_t>(params.seed)),
      backdrop_(camera_.height(), camera_.width(), CV_32FC1, cv::Scalar(params.board.background)) {
    for (int v = 0; v < backdrop_.rows; ++v) {
        float* row = backdrop_.ptr<float>(v);
        for (int u = 0; u < backdrop_.cols; ++u)
            if (std::isnan(bearings_[static_cast<std::size_t>(v) * backdrop_.cols + u].x()))
                row[u] = 0.0f;  // outside the lens
    }
}

std::vector<Eigen::Vector3d> BoardScene::inner_corners_in_print() const {
    const vo::BoardSpec& spec = board_.spec();
    std::vector<Eigen::Vector3d> corners;
    // The white margin is one square wide, so inner corner (i, j) is i + 2 squares across and j + 2 down.
    for (int j = 0; j < spec.inner_rows(); ++j)
        for (int i = 0; i < spec.inner_columns(); ++i)
            corners.emplace_back((i + 2) * spec.square_m, (j + 2) * spec.square_m, 0.0);
    return corners;
}

bool BoardScene::fits(const Pose& T_c_p) const {
    const double width = print_.texels.cols * print_.metres_per_texel,
                 height = print_.texels.rows * print_.metres_per_texel;
    const auto inside = [&](const Eigen::Vector3d& p_p) {
        const auto uv = camera_.project(T_c_p * p_p);
        return uv && uv->x() >= kImageMargin_px && uv->y() >= kImageMargin_px &&
               uv->x() <= camera_.width() - 1 - kImageMargin_px && uv->y() <= camera_.height() - 1 - kImageMargin_px;
    };
    if (params_.board.partial_views) {
        const auto corners = inner_corners_in_print();
        const auto seen = std::count_if(corners.begin(), corners.end(), inside);
        return 2 * seen >= static_cast<long>(corners.size());
    }
    for (int k = 0; k <= kOutlineSamples; ++k) {
        const double s = static_cast<double>(k) / kOutlineSamples;
        if (!inside({s * width, 0, 0}) || !inside({s * width, height, 0}) || !inside({0, s * height, 0}) ||
            !inside({width, s * height, 0}))
            return false;
    }
    return true;
}

Status BoardScene::place_views() {
    const BoardSceneParams& p = params_.board;
    Rng rng(static_cast<std::uint64_t>(params_.seed), kBoardPoseStream);
    const double board_width = p.pattern.columns * p.pattern.square_m;
    const double print_width = print_.texels.cols * print_.metres_per_texel;
    const double print_height = print_.texels.rows * print_.metres_per_texel;
    for (int view = 0; view < params_.frames; ++view) {
        bool placed = false;
        for (int attempt = 0; attempt < kPoseTries && !placed; ++attempt) {
            // Aim at a pixel drawn uniformly over the image, so the rim gets its share of views.
            const auto aim = camera_.unproject(
                Eigen::Vector2d(rng.uniform(0, camera_.width() - 1), rng.uniform(0, camera_.height() - 1)));
            if (!aim || aim->z() < 0.1) continue;
            const double span = rng.uniform(p.min_span_deg, p.max_span_deg) * kDegree;
            const double distance = 0.5 * board_width / std::tan(0.5 * span);
            // The print's normal leans away from the line of sight by up to max_tilt_deg, in a random direction.
            const Eigen::Vector3d sight = aim->normalized();
            Eigen::Vector3d across = sight.unitOrthogonal();
            across = Eigen::AngleAxisd(rng.uniform(0, 360) * kDegree, sight) * across;
            const Eigen::Vector3d z_p = Eigen::AngleAxisd(rng.uniform(0, p.max_tilt_deg) * kDegree, across) * sight;
            // Its x axis follows the camera's x axis, turned about the normal by up to max_roll_deg.
            Eigen::Vector3d x_p = Eigen::Vector3d::UnitX() - z_p.x() * z_p;
            if (x_p.norm() < 1e-3) x_p = Eigen::Vector3d::UnitY() - z_p.y() * z_p;
            x_p = Eigen::AngleAxisd(rng.uniform(-p.max_roll_deg, p.max_roll_deg) * kDegree, z_p) * x_p.normalized();
            Eigen::Matrix3d r_c_p;
            r_c_p.col(0) = x_p;
            r_c_p.col(1) = z_p.cross(x_p);
            r_c_p.col(2) = z_p;
            const Eigen::Vector3d centre = distance * sight;
            const Pose T_c_p(r_c_p, centre - r_c_p * Eigen::Vector3d(0.5 * print_width, 0.5 * print_height, 0));
            if (!fits(T_c_p)) continue;
            poses_.push_back(T_c_p);
            placed = true;
        }
        if (!placed)
            return make_error(log::str("board: found no pose for view ", view, " in ", kPoseTries,
                                       " tries that keeps the board in the image; lower board.min_span_deg or "
                                       "board.max_tilt_deg, or use a ChArUco board with board.partial_views"));
    }
    return {};
}

cv::Mat BoardScene::render_radiance(const Pose& T_c_p) const {
    const int width = camera_.width(), height = camera_.height();
    cv::Mat radiance = backdrop_.clone();
    // Only the pixels around the print are traced: its outline's bounding box, one pixel wider for interpolation.
    const double print_width = print_.texels.cols * print_.metres_per_texel;
    const double print_height = print_.texels.rows * print_.metres_per_texel;
    double u_min = width, u_max = -1, v_min = height, v_max = -1;
    for (int k = 0; k <= kOutlineSamples; ++k) {
        const double s = static_cast<double>(k) / kOutlineSamples;
        for (const Eigen::Vector3d& p_p :
             {Eigen::Vector3d(s * print_width, 0, 0), Eigen::Vector3d(s * print_width, print_height, 0),
              Eigen::Vector3d(0, s * print_height, 0), Eigen::Vector3d(print_width, s * print_height, 0)}) {
            const auto uv = camera_.project(T_c_p * p_p);
            if (!uv) {  // part of the print is outside the lens's field of view: trace the whole image
                u_min = v_min = -1e9;
                u_max = v_max = 1e9;
                continue;
            }
            u_min = std::min(u_min, uv->x());
            u_max = std::max(u_max, uv->x());
            v_min = std::min(v_min, uv->y());
            v_max = std::max(v_max, uv->y());
        }
    }
    const int u0 = std::max(0, static_cast<int>(std::floor(u_min)) - 2),
              u1 = std::min(width - 1, static_cast<int>(std::ceil(u_max)) + 2);
    const int v0 = std::max(0, static_cast<int>(std::floor(v_min)) - 2),
              v1 = std::min(height - 1, static_cast<int>(std::ceil(v_max)) + 2);
    // The interpolation below needs two pixel centres each way; a print that thin at the image's edge shows nothing.
    if (u1 - u0 < 1 || v1 - v0 < 1) return radiance;

    // Print coordinates [texels] at each pixel centre of the box: the pixel's ray met with the print's plane.
    const int box_w = u1 - u0 + 1, box_h = v1 - v0 + 1;
    std::vector<Eigen::Vector2f> texel(static_cast<std::size_t>(box_w) * box_h);
    const Eigen::Matrix3d r_p_c = T_c_p.rotation_matrix().transpose();
    const Eigen::Vector3d normal = T_c_p.rotation_matrix().col(2), origin = T_c_p.translation();
    const double plane_offset = normal.dot(origin);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (int v = v0; v <= v1; ++v) {
        for (int u = u0; u <= u1; ++u) {
            const Eigen::Vector3d ray = bearings_[static_cast<std::size_t>(v) * width + u].cast<double>();
            Eigen::Vector2f& t = texel[static_cast<std::size_t>(v - v0) * box_w + (u - u0)];
            const double facing = normal.dot(ray);
            if (std::isnan(ray.x()) || facing < 1e-6) {
                t = Eigen::Vector2f(nan, nan);
                continue;
            }
            const Eigen::Vector3d p_p = r_p_c * (plane_offset / facing * ray - origin);
            t = (p_p.head<2>() / print_.metres_per_texel).cast<float>();
        }
    }
    // Each sample's print position interpolated between the four pixel centres around it: over one pixel the
    // lens's bending is far below the accuracy a corner can be found to.
    const cv::Mat& texels = print_.texels;
    const float background = static_cast<float>(params_.board.background);
    const auto sample = [&](double x, double y) {
        const int ix = std::clamp(static_cast<int>(std::floor(x)), 0, box_w - 2);
        const int iy = std::clamp(static_cast<int>(std::floor(y)), 0, box_h - 2);
        const float fx = static_cast<float>(x - ix), fy = static_cast<float>(y - iy);
        const std::size_t k = static_cast<std::size_t>(iy) * box_w + ix;
        const Eigen::Vector2f t = (1 - fy) * ((1 - fx) * texel[k] + fx * texel[k + 1]) +
                                  fy * ((1 - fx) * texel[k + box_w] + fx * texel[k + box_w + 1]);
        if (std::isnan(t.x())) return background;
        const int tx = static_cast<int>(std::floor(t.x())), ty = static_cast<int>(std::floor(t.y()));
        if (tx < 0 || ty < 0 || tx >= texels.cols || ty >= texels.rows) return background;
        return kInkRadiance + (kPaperRadiance - kInkRadiance) * (texels.at<std::uint8_t>(ty, tx) / 255.0f);
    };
    constexpr float kSamples = kSupersampling * kSupersampling;
    for (int v = v0; v <= v1; ++v) {
        float* row = radiance.ptr<float>(v);
        for (int u = u0; u <= u1; ++u) {
            if (std::isnan(bearings_[static_cast<std::size_t>(v) * width + u].x())) continue;
            const double x = u - u0, y = v - v0;
            const auto at = [&](int i, int j) {
                return sample(x + (i + 0.5) / kSupersampling - 0.5, y + (j + 0.5) / kSupersampling - 0.5);
            };
            // A pixel whose four outermost samples agree lies inside one square or marker cell: a pixel covers
            // fewer texels than the smallest such cell has, so nothing else can hide between them.
            constexpr int last = kSupersampling - 1;
            const float corner = at(0, 0);
            if (at(last, 0) == corner && at(0, last) == corner && at(last, last) == corner) {
                row[u] = corner;
                continue;
            }
            float sum = 0;
            for (int j = 0; j < kSupersampling; ++j)
                for (int i = 0; i < kSupersampling; ++i) sum += at(i, j);
            row[u] = sum / kSamples;
        }
    }
    return radiance;
}

cv::Mat BoardScene::render(int view) const { return sensor_.encode(render_radiance(pattern_pose(view)), view, 0.0); }

Status write_board_views(const BoardScene& scene, const std::string& folder, const Progress& progress) {
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::path root(folder);
    fs::create_directories(root, ec);
    if (ec) return make_error("cannot create " + root.string() + ": " + ec.message());
    if (auto ok = write_camera_and_params(root, scene.camera().calibration(), scene.params()); !ok) return ok;
    std::string poses;
    for (int k = 0; k < scene.views(); ++k) {
        const Eigen::Matrix<double, 3, 4> m = scene.pattern_pose(k).matrix3x4();
        for (int r = 0; r < 3; ++r) {
            for (int c = 0; c < 4; ++c) {
                char number[32];
                std::snprintf(number, sizeof number, "%.9g", m(r, c));
                poses += (r == 0 && c == 0 ? "" : " ") + std::string(number);
            }
        }
        poses += "\n";
    }
    if (auto ok = write_text_file((root / "board_poses.txt").string(), poses); !ok) return ok;
    return write_images(
        root / "image_0", scene.views(), [&scene](int k) { return scene.render(k); }, progress);
}

}  // namespace kuupvo::synth
