#pragma once
// Camera models: value types with project (camera-frame point -> pixel) and unproject (pixel -> unit bearing).
// Camera frame: x right, y down, z forward (optical axis). Pixel centres are at integer coordinates, as OpenCV.
//
// Each lens model is a small value type, made by its own static create() from plain calibration data
// (common/camera_calibration.hpp); CameraModel holds one of them and is what the rest of kuupvo uses. It picks the
// lens type through the one name table in camera_model.cpp.
//
// Every lens model has a valid field of view: the angles off the optical axis over which its distortion polynomial
// is monotonic, so that project and unproject are one-to-one. Points and pixels outside it give an empty optional.
#include <optional>
#include <utility>
#include <variant>

#include <Eigen/Core>

#include "common/camera_calibration.hpp"
#include "common/result.hpp"

namespace kuupvo::vo {

/// Pinhole with radial-tangential distortion, OpenCV's model and coefficient order: k1 k2 p1 p2 [k3].
class PinholeRadtan {
public:
    /// Checks the intrinsics and coefficient count, and finds where the radial distortion stops being monotonic.
    static Result<PinholeRadtan> create(const CameraCalibration& calibration);

    std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& p_c) const;
    /// Inverts the distortion by Newton iteration.
    std::optional<Eigen::Vector3d> unproject(const Eigen::Vector2d& uv) const;
    /// Largest angle from the optical axis [rad] at which project and unproject are one-to-one.
    double max_angle() const { return max_angle_; }

private:
    PinholeRadtan() = default;
    /// Distorted normalised coordinates of undistorted ones, and the Jacobian d(distorted)/d(undistorted).
    Eigen::Vector2d distort(const Eigen::Vector2d& xy, Eigen::Matrix2d& jacobian) const;
    /// The radial part alone: r (1 + k1 r^2 + k2 r^4 + k3 r^6) of an undistorted normalised radius r, and its slope.
    double distorted_radius(double r) const;
    double distorted_radius_slope(double r) const;

    double fx_ = 0, fy_ = 0, cx_ = 0, cy_ = 0;
    double k1_ = 0, k2_ = 0, p1_ = 0, p2_ = 0, k3_ = 0;
    /// All coefficients zero (rectified images, the virtual pinhole): distort() is the identity to the bit, and
    /// project() skips it and its Jacobian.
    bool undistorted_ = false;
    double max_angle_ = 0;
    double max_radius_ = 0;  ///< tan(max_angle_): largest undistorted normalised radius
};

/// Kannala-Brandt equidistant fisheye, cv::fisheye's model: theta_d = theta (1 + k1 t^2 + k2 t^4 + k3 t^6 + k4 t^8).
class KannalaBrandt {
public:
    /// Checks the intrinsics and coefficient count, and finds where theta_d(theta) stops being monotonic.
    static Result<KannalaBrandt> create(const CameraCalibration& calibration);

    std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& p_c) const;
    /// Inverts theta_d(theta) by Newton iteration safeguarded by bisection.
    std::optional<Eigen::Vector3d> unproject(const Eigen::Vector2d& uv) const;
    /// Largest angle from the optical axis [rad] at which project and unproject are one-to-one; may exceed pi/2
    /// for lenses wider than 180 degrees.
    double max_angle() const { return max_angle_; }

private:
    KannalaBrandt() = default;
    double distorted_angle(double theta) const;
    double distorted_angle_slope(double theta) const;

    double fx_ = 0, fy_ = 0, cx_ = 0, cy_ = 0;
    double k1_ = 0, k2_ = 0, k3_ = 0, k4_ = 0;
    double max_angle_ = 0;
    double max_distorted_angle_ = 0;  ///< distorted_angle(max_angle_)
};

class CameraModel {
public:
    using Lens = std::variant<PinholeRadtan, KannalaBrandt>;

    /// Checks the calibration (image size, positive focal lengths, coefficient count) and that the valid field of
    /// view reaches the middle of every image edge.
    static Result<CameraModel> create(const CameraCalibration& calibration);

    /// Pixel of a camera-frame point; empty when the point is outside the model's valid field of view.
    std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& p_c) const;
    /// Unit bearing of a pixel; empty when the pixel maps outside the valid field of view.
    std::optional<Eigen::Vector3d> unproject(const Eigen::Vector2d& uv) const;

    int width() const { return calibration_.width; }
    int height() const { return calibration_.height; }
    /// Largest angle from the optical axis [rad] of the valid field of view.
    double max_angle() const;
    const CameraCalibration& calibration() const { return calibration_; }
    const Lens& lens() const { return lens_; }

private:
    CameraModel(const CameraCalibration& calibration, Lens lens) : calibration_(calibration), lens_(std::move(lens)) {}

    CameraCalibration calibration_;
    Lens lens_;
};

/// The calibration of the same camera's image resized by `scale` (output pixels per input pixel) as cv::resize
/// does it: the size rounded to whole pixels, each axis scaled by its rounded ratio, pixel centres at integers.
CameraCalibration scaled_calibration(const CameraCalibration& calibration, double scale);

}  // namespace kuupvo::vo
