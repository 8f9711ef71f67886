#pragma once
// Umeyama's least-squares similarity between two point sets (Umeyama, IEEE PAMI 13(4), 1991), as evo uses it to
// align an estimated trajectory to its reference before the absolute error is taken.
#include <cstddef>
#include <string_view>
#include <vector>

#include "common/pose.hpp"
#include "common/result.hpp"
#include "common/trajectory/trajectory.hpp"

namespace kuupvo::eval {

/// none; se3 and sim3: Umeyama over the paired positions; origin: the first estimate pose onto the first reference
/// pose (evo's --align_origin), for paths too short or too straight for a least-squares fit (a turn in place).
enum class AlignMode { none, se3, sim3, origin };

std::string_view align_mode_name(AlignMode mode);

/// p_ref = scale * R_ref_est * p_est + t_ref_est: maps estimate-world coordinates into reference-world ones.
struct Similarity {
    Eigen::Matrix3d R_ref_est = Eigen::Matrix3d::Identity();
    Eigen::Vector3d t_ref_est = Eigen::Vector3d::Zero();
    double scale = 1.0;

    Eigen::Vector3d operator*(const Eigen::Vector3d& p_est) const { return scale * (R_ref_est * p_est) + t_ref_est; }
    /// T_est_b mapped into the reference world: rotation R * R_est_b, position scale * R * p + t (as evo applies it).
    Pose operator*(const Pose& T_est_b) const;
};

/// The similarity that minimises sum |ref_i - (s R est_i + t)|^2 over the first `count` pairs (0: all); scale fixed
/// at 1 unless `with_scale`. An error when fewer than 3 points are used or they lie on a line (rank < 2), or when
/// `count` exceeds the number of points.
Result<Similarity> umeyama(const std::vector<Eigen::Vector3d>& est, const std::vector<Eigen::Vector3d>& ref,
                           bool with_scale, std::size_t count = 0);

/// The rigid transform that maps the estimate's first pose onto the reference's: T_ref_0 * T_est_0^-1. An error
/// when either trajectory is empty.
Result<Similarity> origin_alignment(const Trajectory& est, const Trajectory& ref);

/// The estimate with every pose mapped through `transform`.
Trajectory transformed(const Trajectory& est, const Similarity& transform);

}  // namespace kuupvo::eval
