#include "vo/camera/undistorter.hpp"

#include <cmath>
#include <numbers>

#include <opencv2/core/hal/intrin.hpp>
#include <opencv2/imgproc.hpp>

#include "common/log.hpp"

namespace kuupvo::vo {

Result<Undistorter> Undistorter::create(const CameraModel& camera, const UndistortConfig& config, double scale) {
    CameraCalibration pinhole;
    pinhole.model = CameraModelType::pinhole_radtan;
    pinhole.width = config.width > 0 ? config.width : camera.width();
    pinhole.height = config.height > 0 ? config.height : camera.height();
    pinhole.calibrated = camera.calibration().calibrated;
    if (config.focal_px > 0) {
        pinhole.fx = pinhole.fy = config.focal_px;
    } else if (config.horizontal_fov_deg > 0) {
        const double half_fov = 0.5 * config.horizontal_fov_deg * std::numbers::pi / 180.0;
        pinhole.fx = pinhole.fy = 0.5 * pinhole.width / std::tan(half_fov);
    } else {
        pinhole.fx = camera.calibration().fx;
        pinhole.fy = camera.calibration().fy;
    }
    pinhole.cx = 0.5 * (pinhole.width - 1);
    pinhole.cy = 0.5 * (pinhole.height - 1);
    if (!(scale > 0)) return make_error(log::str("undistort: the scale must be positive, got ", scale));
    if (scale != 1.0) pinhole = scaled_calibration(pinhole, scale);
    auto pinhole_model = CameraModel::create(pinhole);
    if (!pinhole_model) return make_error("vo.undistort: the virtual pinhole is not valid: " + pinhole_model.message());

    // For every virtual pixel, where its ray lands in the camera image; -1 (outside) where it does not.
    cv::Mat map(pinhole.height, pinhole.width, CV_32FC2);
    const double last_u = camera.width() - 1, last_v = camera.height() - 1;
    int seen = 0;
    for (int v = 0; v < pinhole.height; ++v) {
        auto* row = map.ptr<cv::Vec2f>(v);
        for (int u = 0; u < pinhole.width; ++u) {
            const Eigen::Vector3d ray((u - pinhole.cx) / pinhole.fx, (v - pinhole.cy) / pinhole.fy, 1);
            const auto uv = camera.project(ray);
            const bool inside = uv && uv->x() >= 0 && uv->y() >= 0 && uv->x() <= last_u && uv->y() <= last_v;
            row[u] = inside ? cv::Vec2f(static_cast<float>(uv->x()), static_cast<float>(uv->y())) : cv::Vec2f(-1, -1);
            seen += inside;
        }
    }
    if (seen == 0)
        return make_error(log::str("vo.undistort: no pixel of the ", pinhole.width, "x", pinhole.height,
                                   " virtual pinhole sees into the camera image"));
    cv::Mat map_xy, map_fraction;
    cv::convertMaps(map, cv::noArray(), map_xy, map_fraction, CV_16SC2);
    return Undistorter(camera, std::move(*pinhole_model), std::move(map_xy), std::move(map_fraction));
}

Undistorter::Undistorter(CameraModel camera, CameraModel pinhole_model, cv::Mat map_xy, cv::Mat map_fraction)
    : camera_(std::move(camera)),
      pinhole_model_(std::move(pinhole_model)),
      map_xy_(std::move(map_xy)),
      map_fraction_(std::move(map_fraction)),
      shift_(find_uniform_shift(map_xy_, map_fraction_, cv::Size(camera_.width(), camera_.height()))) {
    if (!shift_) return;
    // The shift path stands in for cv::remap only where it gives the same image to the bit: the weights and the
    // rounding below are cv::remap's fixed-point ones, and this checks them against the OpenCV at hand once.
    cv::Mat probe(camera_.height(), camera_.width(), CV_8UC1), by_remap, by_shift;
    cv::RNG(1).fill(probe, cv::RNG::UNIFORM, 0, 256);
    remap(probe, by_remap, cv::Rect(cv::Point(), map_xy_.size()));
    shift(*shift_, probe, by_shift);
    if (cv::norm(by_remap, by_shift, cv::NORM_INF) != 0) {
        log::warn("undistort", "the shift path differs from cv::remap in this OpenCV; it falls back to OpenCV");
        shift_.reset();
    }
}

std::optional<Undistorter::UniformShift> Undistorter::find_uniform_shift(const cv::Mat& map_xy,
                                                                         const cv::Mat& map_fraction,
                                                                         cv::Size camera_size) {
    const cv::Point centre(map_xy.cols / 2, map_xy.rows / 2);
    const cv::Vec2s source = map_xy.at<cv::Vec2s>(centre);
    const cv::Point offset(source[0] - centre.x, source[1] - centre.y);
    const int fraction = map_fraction.at<std::uint16_t>(centre);
    // Output pixels whose source neighbourhood (x, y) .. (x + 1, y + 1) lies inside the camera image.
    const int u_begin = std::max(0, -offset.x), u_end = std::min(map_xy.cols, camera_size.width - 1 - offset.x);
    const int v_begin = std::max(0, -offset.y), v_end = std::min(map_xy.rows, camera_size.height - 1 - offset.y);
    if (u_end <= u_begin || v_end <= v_begin) return std::nullopt;
    for (int v = v_begin; v < v_end; ++v) {
        const auto* positions = map_xy.ptr<cv::Vec2s>(v);
        const auto* fractions = map_fraction.ptr<std::uint16_t>(v);
        for (int u = u_begin; u < u_end; ++u) {
            if (positions[u][0] != u + offset.x || positions[u][1] != v + offset.y || fractions[u] != fraction)
                return std::nullopt;
        }
    }
    // cv::convertMaps packs the fraction as row * 32 + column, in 32nds of a pixel; cv::remap's bilinear weights
    // are the products of (32 - f) and f, times 32, so that they sum to 2^15.
    const int fx = fraction % cv::INTER_TAB_SIZE, fy = fraction / cv::INTER_TAB_SIZE;
    constexpr int kTab = cv::INTER_TAB_SIZE, kScale = (1 << 15) / (cv::INTER_TAB_SIZE * cv::INTER_TAB_SIZE);
    return UniformShift{offset,
                        {(kTab - fx) * (kTab - fy) * kScale, fx * (kTab - fy) * kScale, (kTab - fx) * fy * kScale,
                         fx * fy * kScale},
                        cv::Rect(u_begin, v_begin, u_end - u_begin, v_end - v_begin)};
}

Status Undistorter::apply(const cv::Mat& camera_image, cv::Mat& out) const {
    if (camera_image.cols != camera_.width() || camera_image.rows != camera_.height())
        return make_error(log::str("undistort: image is ", camera_image.cols, "x", camera_image.rows,
                                   " but the camera calibration is for ", camera_.width(), "x", camera_.height()));
    if (shift_ && camera_image.type() == CV_8UC1)
        shift(*shift_, camera_image, out);
    else
        remap(camera_image, out, cv::Rect(cv::Point(), map_xy_.size()));
    return {};
}

void Undistorter::remap(const cv::Mat& camera_image, cv::Mat& out, const cv::Rect& region) const {
    cv::remap(camera_image, out, map_xy_(region), map_fraction_(region), cv::INTER_LINEAR, cv::BORDER_CONSTANT,
              cv::Scalar::all(0));
}

// cv::remap gathers each pixel's four neighbours through the table; a uniform shift reads them from two rows in
// order, eight pixels to a vector.
void Undistorter::shift(const UniformShift& shift, const cv::Mat& camera_image, cv::Mat& out) const {
    out.create(map_xy_.size(), CV_8UC1);
    const cv::Rect& in = shift.interior;
    // The rim, where a neighbour lies outside the camera image, is cv::remap's, pixel for pixel.
    const cv::Rect rims[] = {cv::Rect(0, 0, out.cols, in.y),
                             cv::Rect(0, in.y + in.height, out.cols, out.rows - in.y - in.height),
                             cv::Rect(0, in.y, in.x, in.height),
                             cv::Rect(in.x + in.width, in.y, out.cols - in.x - in.width, in.height)};
    for (const cv::Rect& rim : rims) {
        if (rim.area() == 0) continue;
        cv::Mat part = out(rim);
        remap(camera_image, part, rim);
    }
    const cv::Point offset = shift.source_offset;
    const auto [w00, w01, w10, w11] = shift.weights;
    if (w00 == 1 << 15) {  // a whole-pixel shift; its weight would not fit the vector lanes' 16 bits
        camera_image(in + offset).copyTo(out(in));
        return;
    }
    const cv::v_int16x8 top(w00, w01, w00, w01, w00, w01, w00, w01);
    const cv::v_int16x8 bottom(w10, w11, w10, w11, w10, w11, w10, w11);
    const cv::v_int32x4 half = cv::v_setall_s32(1 << 14);
    const int u_end = in.x + in.width;
    for (int v = in.y; v < in.y + in.height; ++v) {
        // Output column u reads source columns u + offset.x and the one after it.
        const std::uint8_t* upper = camera_image.ptr<std::uint8_t>(v + offset.y) + offset.x;
        const std::uint8_t* lower = camera_image.ptr<std::uint8_t>(v + offset.y + 1) + offset.x;
        std::uint8_t* row = out.ptr<std::uint8_t>(v);
        int u = in.x;
        for (; u + 8 <= u_end; u += 8) {
            const auto load = [](const std::uint8_t* p) { return cv::v_reinterpret_as_s16(cv::v_load_expand(p)); };
            cv::v_int16x8 upper_low, upper_high, lower_low, lower_high;
            cv::v_zip(load(upper + u), load(upper + u + 1), upper_low, upper_high);
            cv::v_zip(load(lower + u), load(lower + u + 1), lower_low, lower_high);
            const cv::v_int32x4 low = (cv::v_dotprod(upper_low, top) + cv::v_dotprod(lower_low, bottom) + half) >> 15;
            const cv::v_int32x4 high =
                (cv::v_dotprod(upper_high, top) + cv::v_dotprod(lower_high, bottom) + half) >> 15;
            cv::v_pack_u_store(row + u, cv::v_pack(low, high));
        }
        for (; u < u_end; ++u)
            row[u] = static_cast<std::uint8_t>(
                (upper[u] * w00 + upper[u + 1] * w01 + lower[u] * w10 + lower[u + 1] * w11 + (1 << 14)) >> 15);
    }
}

}  // namespace kuupvo::vo
