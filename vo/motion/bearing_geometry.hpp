#pragma once
// Small geometry on unit bearing vectors shared by the motion estimators, the triangulation and the bundle
// adjustment. Angles are in radians; an angular error times the focal length [px] is the pixel error near the image
// centre, which is how the pixel thresholds of the config are applied.
#include <cmath>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "common/pose.hpp"
#include "vo/motion/motion_config.hpp"

namespace kuupvo::vo {

constexpr double kPi = 3.14159265358979323846;
inline double deg_to_rad(double deg) { return deg * kPi / 180.0; }
inline double rad_to_deg(double rad) { return rad * 180.0 / kPi; }

/// Angle between two vectors in [0, pi], accurate for small angles too (atan2 of cross and dot).
inline double angle_between(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return std::atan2(a.cross(b).norm(), a.dot(b));
}

/// The angle between `bearing` and `reference_bearing` turned by R_cur_ref, times the focal length [px]: what the
/// translation alone moved a point between two views (the rotation taken out), as the keyframe rules measure it.
inline double derotated_distance_px(const Eigen::Matrix3d& R_cur_ref, const Eigen::Vector3d& reference_bearing,
                                    const Eigen::Vector3d& bearing, double focal_px) {
    return focal_px * angle_between(R_cur_ref * reference_bearing, bearing);
}

/// The cross-product matrix: skew(a) * b = a x b.
inline Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
    Eigen::Matrix3d m;
    m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
    return m;
}

/// A left update of a transform by xi = (w, v): (exp([w]x), v) * T, so that a point it maps moves as
/// p -> exp([w]x) p + v.
inline Pose exp_se3_left(const Eigen::Matrix<double, 6, 1>& xi, const Pose& T) {
    const Eigen::Vector3d omega = xi.head<3>();
    const double angle = omega.norm();
    const Eigen::Quaterniond dq =
        angle < 1e-12 ? Eigen::Quaterniond::Identity() : Eigen::Quaterniond(Eigen::AngleAxisd(angle, omega / angle));
    return Pose(dq * T.rotation(), dq * T.translation() + xi.tail<3>());
}

/// Median of a vector's values (reorders it); 0 for an empty vector.
double median_in_place(std::vector<double>& values);

/// Why a triangulated point was kept or dropped.
enum class TriangulationCheck { ok, parallel_rays, behind_camera, low_angle, high_error };

struct TriangulatedPoint {
    Eigen::Vector3d p_w = Eigen::Vector3d::Zero();  ///< the point in the frame the two poses map into
    double ray_angle_rad = 0;                       ///< angle between the two viewing rays at the point
    TriangulationCheck check = TriangulationCheck::parallel_rays;
};

/// Midpoint triangulation of one point seen as bearing_a from camera a and bearing_b from camera b, with the
/// cheirality, ray-angle and reprojection checks of `config`. T_w_a and T_w_b map camera coordinates into one
/// common frame (the world, or camera a itself when T_w_a is the identity).
TriangulatedPoint triangulate(const Pose& T_w_a, const Pose& T_w_b, const Eigen::Vector3d& bearing_a,
                              const Eigen::Vector3d& bearing_b, const TriangulationConfig& config, double focal_px);

/// Inverse depth along `bearing_b` (in camera b's frame, in the poses' units) of a point seen as `bearing_a` from
/// camera a, with T_a_b mapping camera b's coordinates into a's: the least-squares solution of the ray through
/// `bearing_a` meeting the point, never negative. 0 (a point at infinity) where the baseline seen from `bearing_a`
/// is nil, as in a pure rotation. The point in b is then bearing_b / inverse_depth, and in a third camera c it lies
/// along R_c_b * bearing_b + inverse_depth * t_c_b, which holds at infinity too.
double inverse_depth_along(const Pose& T_a_b, const Eigen::Vector3d& bearing_a, const Eigen::Vector3d& bearing_b);

/// Rotation that best maps the `from` bearings onto the `to` bearings (Kabsch, least squares); `use` selects the
/// pairs (all when empty). Needs two non-parallel pairs.
Eigen::Matrix3d fit_rotation(const std::vector<Eigen::Vector3d>& from, const std::vector<Eigen::Vector3d>& to,
                             const std::vector<unsigned char>& use);

}  // namespace kuupvo::vo
