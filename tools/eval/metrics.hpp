#pragma once
// Trajectory error metrics, defined as evo 1.38.1 defines them (APE, RPE) and as the KITTI odometry devkit defines
// its benchmark metric. Inputs are paired trajectories (see association.hpp): pose i of the reference belongs to
// pose i of the estimate.
#include <cstddef>
#include <string_view>
#include <vector>

#include "common/result.hpp"
#include "common/trajectory/trajectory.hpp"

namespace kuupvo::eval {

/// Summary of a list of errors, as evo prints it: std is the population standard deviation, median the mean of
/// the two middle values for an even count, sse the sum of squares.
struct ErrorStats {
    std::size_t count = 0;
    double rmse = 0, mean = 0, median = 0, std = 0, min = 0, max = 0, sse = 0;
};
ErrorStats statistics(std::vector<double> errors);

/// Per pose: |p_ref - p_est| in metres.
std::vector<double> ape_translation(const Trajectory& ref, const Trajectory& est);
/// Per pose: rotation angle of T_ref^-1 T_est in degrees.
std::vector<double> ape_rotation_deg(const Trajectory& ref, const Trajectory& est);

enum class DeltaUnit { frames, metres };
std::string_view delta_unit_name(DeltaUnit unit);

struct RpeOptions {
    double delta = 1;  ///< pair spacing, in frames (whole number >= 1) or metres (> 0)
    DeltaUnit unit = DeltaUnit::frames;
    bool all_pairs = false;             ///< every start pose instead of consecutive, non-overlapping pairs
    bool pairs_from_reference = false;  ///< measure the path in metres along the reference (evo: along the estimate)
    double relative_tolerance = 0.1;    ///< all_pairs in metres: accept |path - delta| <= tolerance * delta
};

/// Index pairs (i, j) over which the relative error is taken, as evo's filter_pairs_by_index / _by_path.
Result<std::vector<std::pair<std::size_t, std::size_t>>> rpe_pairs(const Trajectory& ref, const Trajectory& est,
                                                                   const RpeOptions& options);

struct RpeErrors {
    std::vector<double> translation;   ///< |t(E)| in metres per pair, E = (Q_i^-1 Q_j)^-1 (P_i^-1 P_j)
    std::vector<double> rotation_deg;  ///< rotation angle of E in degrees per pair
};
Result<RpeErrors> rpe(const Trajectory& ref, const Trajectory& est, const RpeOptions& options);

/// The KITTI odometry devkit metric (evaluate_odometry.cpp): from every `step`-th frame, for each length L, the
/// first frame whose reference path distance exceeds the start's by more than L closes a segment; its error
/// E = (P_i^-1 P_j)^-1 (Q_i^-1 Q_j) gives |t(E)| / L and angle(E) / L.
struct KittiSegmentStats {
    double length_m = 0;
    std::size_t segments = 0;
    double translation_percent = 0;    ///< mean |t(E)| / L * 100
    double rotation_deg_per_100m = 0;  ///< mean angle(E) / L in degrees per 100 m
};
struct KittiResult {
    std::vector<KittiSegmentStats> per_length;  ///< lengths with at least one segment
    std::size_t segments = 0;
    double translation_percent = 0;  ///< mean over all segments of all lengths, as the devkit averages
    double rotation_deg_per_100m = 0;
};
/// The benchmark's lengths.
std::vector<double> kitti_standard_lengths();
/// An error when no segment of any length fits in the reference path.
Result<KittiResult> kitti_metric(const Trajectory& ref, const Trajectory& est, const std::vector<double>& lengths_m,
                                 std::size_t step = 10);

}  // namespace kuupvo::eval
