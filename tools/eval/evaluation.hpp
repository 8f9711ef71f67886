#pragma once
// One evaluation of an estimate against a reference: association, alignment and every metric, as kuupvo-eval
// prints and saves it.
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/result.hpp"
#include "common/trajectory/trajectory.hpp"
#include "tools/eval/alignment.hpp"
#include "tools/eval/association.hpp"
#include "tools/eval/metrics.hpp"

namespace kuupvo::eval {

enum class AssociateBy { time, index };

struct EvalOptions {
    AssociateBy associate_by = AssociateBy::time;
    double max_time_diff_s = 0.01;  ///< evo's default
    AlignMode align = AlignMode::none;
    std::size_t align_first = 0;  ///< align on the first N pairs only; 0: all
    RpeOptions rpe;
    std::vector<double> kitti_lengths_m = kitti_standard_lengths();
    std::size_t kitti_step = 10;  ///< frames between segment starts, as the devkit
};

struct EvalReport {
    EvalOptions options;
    std::size_t ref_poses = 0, est_poses = 0, pairs = 0;
    double coverage = 0;           ///< share of reference poses with a paired estimate
    double ref_path_length_m = 0;  ///< along the paired reference poses
    Similarity alignment;          ///< identity when options.align is none
    ErrorStats ape_translation_m, ape_rotation_deg;
    ErrorStats rpe_translation_m, rpe_rotation_deg;
    std::optional<KittiResult> kitti;  ///< absent when the path is shorter than every length
    std::string kitti_note;            ///< why it is absent
    /// The paired poses after alignment, with the per-pose translation error, for plots.
    TrajectoryPair aligned;
    std::vector<double> ape_translation_per_pose;
};

/// Associates, aligns (when asked) and computes every metric. Errors: no pairs, degenerate alignment, an RPE delta
/// that yields no pair.
Result<EvalReport> evaluate(const Trajectory& ref, const Trajectory& est, const EvalOptions& options);

/// A readable table of every number.
std::string format_table(const EvalReport& report);
/// Every number, with the options that produced them.
nlohmann::json to_json(const EvalReport& report);

}  // namespace kuupvo::eval
