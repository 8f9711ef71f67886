#include "vo/camera/camera_model.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include <Eigen/LU>

#include "common/log.hpp"

namespace kuupvo::vo {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDegree = kPi / 180.0;

// A pinhole model past 80 degrees off axis spreads one degree over more than half a focal length of image;
// no pinhole lens images there, and Newton on the distortion polynomial loses accuracy far out.
constexpr double kPinholeAngleCap = 80.0 * kDegree;
// The equidistant model is defined up to the backward direction.
constexpr double kFisheyeAngleCap = kPi;

Status check_intrinsics(const CameraCalibration& c) {
    const auto positive = [](double v) { return std::isfinite(v) && v > 0; };
    if (!positive(c.fx) || !positive(c.fy))
        return make_error(
            log::str("camera calibration: focal lengths must be positive, got fx = ", c.fx, ", fy = ", c.fy, " [px]"));
    if (!std::isfinite(c.cx) || !std::isfinite(c.cy))
        return make_error(log::str("camera calibration: principal point is not finite: cx = ", c.cx, ", cy = ", c.cy));
    if (c.width <= 0 || c.height <= 0)
        return make_error(log::str("camera calibration: image size must be positive, got ", c.width, "x", c.height));
    if (!c.distortion_size_ok())
        return make_error(log::str("camera calibration: ", name_of(c.model, kCameraModelNames), " got ",
                                   c.distortion.size(), " distortion coefficients; ",
                                   c.model == CameraModelType::pinhole_radtan
                                       ? "it takes 0, 4 (k1 k2 p1 p2) or 5 (k1 k2 p1 p2 k3)"
                                       : "it takes 0 or 4 (k1 k2 k3 k4)"));
    for (double k : c.distortion)
        if (!std::isfinite(k)) return make_error("camera calibration: a distortion coefficient is not finite");
    return {};
}

double coefficient(const CameraCalibration& c, std::size_t i) { return i < c.distortion.size() ? c.distortion[i] : 0; }

/// Largest x in [0, upper] with slope(t) > 0 for all t in [0, x), found on a fine scan refined by bisection.
template <class Slope>
double monotonic_limit(const Slope& slope, double upper) {
    constexpr int kSteps = 2000;
    double previous = 0;
    for (int i = 1; i <= kSteps; ++i) {
        const double x = upper * i / kSteps;
        if (slope(x) > 0) {
            previous = x;
            continue;
        }
        double low = previous, high = x;
        for (int k = 0; k < 60; ++k) {
            const double mid = 0.5 * (low + high);
            (slope(mid) > 0 ? low : high) = mid;
        }
        return low;
    }
    return upper;
}

/// The x in [0, upper] with value(x) = target, for a value(x) increasing on [0, upper] from value(0) = 0: Newton's
/// method kept inside a shrinking bracket by bisection, so it converges even where the slope nears zero.
template <class Value, class Slope>
double invert_increasing(const Value& value, const Slope& slope, double target, double upper) {
    double low = 0, high = upper;
    double x = std::min(target, upper);
    for (int iteration = 0; iteration < 100; ++iteration) {
        const double residual = value(x) - target;
        if (std::abs(residual) <= 1e-15 * (1 + target)) break;
        (residual > 0 ? high : low) = x;
        const double dx = slope(x);
        double next = dx > 0 ? x - residual / dx : low - 1;
        if (!(next > low && next < high)) next = 0.5 * (low + high);
        if (std::abs(next - x) <= 1e-16 * (1 + x)) break;
        x = next;
    }
    return x;
}

}  // namespace

// ---- PinholeRadtan ----------------------------------------------------------------------------------------------

Result<PinholeRadtan> PinholeRadtan::create(const CameraCalibration& c) {
    if (auto ok = check_intrinsics(c); !ok) return ok.error();
    PinholeRadtan lens;
    lens.fx_ = c.fx;
    lens.fy_ = c.fy;
    lens.cx_ = c.cx;
    lens.cy_ = c.cy;
    lens.k1_ = coefficient(c, 0);
    lens.k2_ = coefficient(c, 1);
    lens.p1_ = coefficient(c, 2);
    lens.p2_ = coefficient(c, 3);
    lens.k3_ = coefficient(c, 4);
    lens.undistorted_ = lens.k1_ == 0 && lens.k2_ == 0 && lens.p1_ == 0 && lens.p2_ == 0 && lens.k3_ == 0;
    // The model is one-to-one out to the first radius where the Jacobian of the distortion stops being positive
    // definite in some direction: without tangential terms, where d/dr of the distorted radius reaches zero.
    const auto smallest_determinant = [&lens](double r) {
        constexpr int kAzimuths = 72;
        double smallest = std::numeric_limits<double>::infinity();
        Eigen::Matrix2d jacobian;
        for (int i = 0; i < kAzimuths; ++i) {
            const double phi = 2 * kPi * i / kAzimuths;
            lens.distort(Eigen::Vector2d(r * std::cos(phi), r * std::sin(phi)), jacobian);
            smallest = std::min(smallest, jacobian.determinant());
        }
        return smallest;
    };
    lens.max_radius_ = monotonic_limit(smallest_determinant, std::tan(kPinholeAngleCap));
    lens.max_angle_ = std::atan(lens.max_radius_);
    return lens;
}

double PinholeRadtan::distorted_radius(double r) const {
    const double r2 = r * r;
    return r * (1 + r2 * (k1_ + r2 * (k2_ + r2 * k3_)));
}

double PinholeRadtan::distorted_radius_slope(double r) const {
    const double r2 = r * r;
    return 1 + r2 * (3 * k1_ + r2 * (5 * k2_ + r2 * 7 * k3_));
}

Eigen::Vector2d PinholeRadtan::distort(const Eigen::Vector2d& xy, Eigen::Matrix2d& jacobian) const {
    const double x = xy.x(), y = xy.y();
    const double r2 = x * x + y * y;
    const double radial = 1 + r2 * (k1_ + r2 * (k2_ + r2 * k3_));
    const double dradial_dr2 = k1_ + r2 * (2 * k2_ + r2 * 3 * k3_);
    const double xd = x * radial + 2 * p1_ * x * y + p2_ * (r2 + 2 * x * x);
    const double yd = y * radial + p1_ * (r2 + 2 * y * y) + 2 * p2_ * x * y;
    jacobian(0, 0) = radial + 2 * x * x * dradial_dr2 + 2 * p1_ * y + 6 * p2_ * x;
    jacobian(0, 1) = 2 * x * y * dradial_dr2 + 2 * p1_ * x + 2 * p2_ * y;
    jacobian(1, 0) = 2 * x * y * dradial_dr2 + 2 * p1_ * x + 2 * p2_ * y;
    jacobian(1, 1) = radial + 2 * y * y * dradial_dr2 + 6 * p1_ * y + 2 * p2_ * x;
    return {xd, yd};
}

std::optional<Eigen::Vector2d> PinholeRadtan::project(const Eigen::Vector3d& p_c) const {
    if (!(p_c.z() > 0)) return std::nullopt;
    const Eigen::Vector2d xy = p_c.head<2>() / p_c.z();
    if (xy.squaredNorm() > max_radius_ * max_radius_) return std::nullopt;
    if (undistorted_) return Eigen::Vector2d(fx_ * xy.x() + cx_, fy_ * xy.y() + cy_);
    Eigen::Matrix2d unused;
    const Eigen::Vector2d d = distort(xy, unused);
    return Eigen::Vector2d(fx_ * d.x() + cx_, fy_ * d.y() + cy_);
}

std::optional<Eigen::Vector3d> PinholeRadtan::unproject(const Eigen::Vector2d& uv) const {
    const Eigen::Vector2d target((uv.x() - cx_) / fx_, (uv.y() - cy_) / fy_);
    // Start from the radial part inverted alone, which is monotonic up to max_radius_; Newton on the full model
    // then adds the (small) tangential part. Straight from the distorted point Newton can leave the valid region.
    const double target_radius = target.norm();
    Eigen::Vector2d xy = target;
    if (target_radius > 0) {
        xy *= invert_increasing([this](double r) { return distorted_radius(r); },
                                [this](double r) { return distorted_radius_slope(r); }, target_radius, max_radius_) /
              target_radius;
    }
    Eigen::Matrix2d jacobian;
    Eigen::Vector2d residual = distort(xy, jacobian) - target;
    for (int iteration = 0; iteration < 20 && residual.squaredNorm() > 1e-28; ++iteration) {
        if (std::abs(jacobian.determinant()) < 1e-12) return std::nullopt;
        xy -= jacobian.inverse() * residual;
        if (!xy.allFinite()) return std::nullopt;
        residual = distort(xy, jacobian) - target;
    }
    // Far out the polynomial's rounding limits the residual; 1e-10 of a focal length is still far below a pixel.
    if (residual.norm() > 1e-10 * (1 + target_radius) || xy.squaredNorm() > max_radius_ * max_radius_)
        return std::nullopt;
    return Eigen::Vector3d(xy.x(), xy.y(), 1).normalized();
}

// ---- KannalaBrandt ----------------------------------------------------------------------------------------------

Result<KannalaBrandt> KannalaBrandt::create(const CameraCalibration& c) {
    if (auto ok = check_intrinsics(c); !ok) return ok.error();
    KannalaBrandt lens;
    lens.fx_ = c.fx;
    lens.fy_ = c.fy;
    lens.cx_ = c.cx;
    lens.cy_ = c.cy;
    lens.k1_ = coefficient(c, 0);
    lens.k2_ = coefficient(c, 1);
    lens.k3_ = coefficient(c, 2);
    lens.k4_ = coefficient(c, 3);
    lens.max_angle_ = monotonic_limit([&lens](double t) { return lens.distorted_angle_slope(t); }, kFisheyeAngleCap);
    lens.max_distorted_angle_ = lens.distorted_angle(lens.max_angle_);
    return lens;
}

double KannalaBrandt::distorted_angle(double theta) const {
    const double t2 = theta * theta;
    return theta * (1 + t2 * (k1_ + t2 * (k2_ + t2 * (k3_ + t2 * k4_))));
}

double KannalaBrandt::distorted_angle_slope(double theta) const {
    const double t2 = theta * theta;
    return 1 + t2 * (3 * k1_ + t2 * (5 * k2_ + t2 * (7 * k3_ + t2 * 9 * k4_)));
}

std::optional<Eigen::Vector2d> KannalaBrandt::project(const Eigen::Vector3d& p_c) const {
    const double r = p_c.head<2>().norm();
    if (r == 0 && !(p_c.z() > 0)) return std::nullopt;  // the origin, or straight behind the camera
    const double theta = std::atan2(r, p_c.z());
    if (theta > max_angle_) return std::nullopt;
    // theta_d / r tends to 1 / z on the optical axis, where r and theta vanish together.
    const double scale = r > 1e-12 * std::abs(p_c.z()) ? distorted_angle(theta) / r : 1 / p_c.z();
    return Eigen::Vector2d(fx_ * p_c.x() * scale + cx_, fy_ * p_c.y() * scale + cy_);
}

std::optional<Eigen::Vector3d> KannalaBrandt::unproject(const Eigen::Vector2d& uv) const {
    const Eigen::Vector2d m((uv.x() - cx_) / fx_, (uv.y() - cy_) / fy_);
    const double theta_d = m.norm();
    if (theta_d > max_distorted_angle_) return std::nullopt;
    if (theta_d < 1e-15) return Eigen::Vector3d(0, 0, 1);
    const double theta = invert_increasing([this](double t) { return distorted_angle(t); },
                                           [this](double t) { return distorted_angle_slope(t); }, theta_d, max_angle_);
    const double s = std::sin(theta) / theta_d;
    return Eigen::Vector3d(m.x() * s, m.y() * s, std::cos(theta));
}

// ---- CameraModel ------------------------------------------------------------------------------------------------

namespace {

template <class LensType>
Result<CameraModel::Lens> make_lens(const CameraCalibration& c) {
    auto lens = LensType::create(c);
    if (!lens) return lens.error();
    return CameraModel::Lens(std::move(*lens));
}

struct LensFactory {
    CameraModelType type;
    Result<CameraModel::Lens> (*create)(const CameraCalibration&);
};

// The one table from calibration model types to lens models.
constexpr std::array<LensFactory, 2> kLensFactories{{
    {CameraModelType::pinhole_radtan, &make_lens<PinholeRadtan>},
    {CameraModelType::kannala_brandt, &make_lens<KannalaBrandt>},
}};

}  // namespace

Result<CameraModel> CameraModel::create(const CameraCalibration& calibration) {
    const LensFactory* factory = nullptr;
    for (const auto& entry : kLensFactories)
        if (entry.type == calibration.model) factory = &entry;
    if (!factory) return make_error("camera calibration: unknown camera model type");
    auto lens = factory->create(calibration);
    if (!lens) return lens.error();
    CameraModel model(calibration, std::move(*lens));
    // Where the distortion folds back inside the image, the calibration cannot describe the image.
    const double u_mid = 0.5 * (calibration.width - 1), v_mid = 0.5 * (calibration.height - 1);
    const std::array<Eigen::Vector2d, 4> edge_middles{
        {{0, v_mid}, {calibration.width - 1.0, v_mid}, {u_mid, 0}, {u_mid, calibration.height - 1.0}}};
    for (const auto& uv : edge_middles) {
        if (!model.unproject(uv))
            return make_error(log::str("camera calibration: the image edge pixel (", uv.x(), ", ", uv.y(),
                                       ") lies outside the valid field of view, which ends ",
                                       model.max_angle() / kDegree,
                                       " degrees off axis where the distortion stops being monotonic; "
                                       "check the distortion coefficients and their order"));
    }
    return model;
}

std::optional<Eigen::Vector2d> CameraModel::project(const Eigen::Vector3d& p_c) const {
    return std::visit([&p_c](const auto& lens) { return lens.project(p_c); }, lens_);
}

std::optional<Eigen::Vector3d> CameraModel::unproject(const Eigen::Vector2d& uv) const {
    return std::visit([&uv](const auto& lens) { return lens.unproject(uv); }, lens_);
}

double CameraModel::max_angle() const {
    return std::visit([](const auto& lens) { return lens.max_angle(); }, lens_);
}

CameraCalibration scaled_calibration(const CameraCalibration& calibration, double scale) {
    CameraCalibration c = calibration;
    c.width = std::max(1, static_cast<int>(std::lround(calibration.width * scale)));
    c.height = std::max(1, static_cast<int>(std::lround(calibration.height * scale)));
    // Per axis, the scale the rounded size really has, as cv::resize applies it.
    const double sx = static_cast<double>(c.width) / calibration.width;
    const double sy = static_cast<double>(c.height) / calibration.height;
    c.fx = calibration.fx * sx;
    c.fy = calibration.fy * sy;
    // The image's outer edge, at -0.5 px with pixel centres at integers, stays at -0.5.
    c.cx = (calibration.cx + 0.5) * sx - 0.5;
    c.cy = (calibration.cy + 0.5) * sy - 0.5;
    return c;
}

}  // namespace kuupvo::vo
