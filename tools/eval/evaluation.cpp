#include "tools/eval/evaluation.hpp"

#include <cstdio>
#include <sstream>

#include "common/log.hpp"

namespace kuupvo::eval {
namespace {

nlohmann::json stats_json(const ErrorStats& s) {
    return {{"count", s.count}, {"rmse", s.rmse}, {"mean", s.mean}, {"median", s.median},
            {"std", s.std},     {"min", s.min},   {"max", s.max},   {"sse", s.sse}};
}

std::string stats_row(const char* name, const char* unit, const ErrorStats& s) {
    char line[256];
    std::snprintf(line, sizeof line, "%-22s %-5s %12.6f %12.6f %12.6f %12.6f %12.6f %12.6f %8zu\n", name, unit, s.rmse,
                  s.mean, s.median, s.std, s.min, s.max, s.count);
    return line;
}

}  // namespace

Result<EvalReport> evaluate(const Trajectory& ref, const Trajectory& est, const EvalOptions& options) {
    auto association = options.associate_by == AssociateBy::time ? associate_by_time(ref, est, options.max_time_diff_s)
                                                                 : associate_by_index(ref, est);
    if (!association) return association.error();

    EvalReport report;
    report.options = options;
    report.ref_poses = ref.size();
    report.est_poses = est.size();
    report.pairs = association->size();
    report.coverage = coverage(*association, ref.size());
    TrajectoryPair pair = paired(ref, est, *association);
    report.ref_path_length_m = pair.ref.path_length();

    if (options.align != AlignMode::none) {
        auto alignment = options.align == AlignMode::origin
                             ? origin_alignment(pair.est, pair.ref)
                             : umeyama(pair.est.positions(), pair.ref.positions(), options.align == AlignMode::sim3,
                                       options.align_first);
        if (!alignment) return alignment.error();
        report.alignment = *alignment;
        pair.est = transformed(pair.est, report.alignment);
    }

    report.ape_translation_per_pose = ape_translation(pair.ref, pair.est);
    report.ape_translation_m = statistics(report.ape_translation_per_pose);
    report.ape_rotation_deg = statistics(ape_rotation_deg(pair.ref, pair.est));

    auto relative = rpe(pair.ref, pair.est, options.rpe);
    if (!relative) return relative.error();
    report.rpe_translation_m = statistics(relative->translation);
    report.rpe_rotation_deg = statistics(relative->rotation_deg);

    auto kitti = kitti_metric(pair.ref, pair.est, options.kitti_lengths_m, options.kitti_step);
    if (kitti)
        report.kitti = *kitti;
    else
        report.kitti_note = kitti.message();

    report.aligned = std::move(pair);
    return report;
}

std::string format_table(const EvalReport& report) {
    const EvalOptions& o = report.options;
    std::ostringstream out;
    out << "poses: reference " << report.ref_poses << ", estimate " << report.est_poses << ", paired " << report.pairs
        << " (by " << (o.associate_by == AssociateBy::time ? "time" : "index");
    if (o.associate_by == AssociateBy::time) out << ", max diff " << o.max_time_diff_s << " s";
    char coverage[64];
    std::snprintf(coverage, sizeof coverage, "%.2f %%", 100.0 * report.coverage);
    out << "), coverage " << coverage << ", reference path " << report.ref_path_length_m << " m\n";
    out << "alignment: " << align_mode_name(o.align);
    if (o.align != AlignMode::none) {
        out << (o.align_first ? log::str(" on the first ", o.align_first, " pairs") : std::string()) << ", scale "
            << report.alignment.scale << ", rotation "
            << Eigen::AngleAxisd(report.alignment.R_ref_est).angle() * 180.0 / M_PI << " deg, translation ["
            << report.alignment.t_ref_est.transpose() << "] m";
    }
    out << "\n\n";
    char header[256];
    std::snprintf(header, sizeof header, "%-22s %-5s %12s %12s %12s %12s %12s %12s %8s\n", "metric", "unit", "rmse",
                  "mean", "median", "std", "min", "max", "count");
    out << header;
    out << stats_row("APE translation", "m", report.ape_translation_m);
    out << stats_row("APE rotation", "deg", report.ape_rotation_deg);
    out << stats_row("RPE translation", "m", report.rpe_translation_m);
    out << stats_row("RPE rotation", "deg", report.rpe_rotation_deg);
    out << "  (RPE: delta " << o.rpe.delta << " " << delta_unit_name(o.rpe.unit) << ", "
        << (o.rpe.all_pairs ? "all" : "consecutive") << " pairs";
    if (o.rpe.unit == DeltaUnit::metres)
        out << ", path along the " << (o.rpe.pairs_from_reference ? "reference" : "estimate");
    out << ")\n\n";
    if (report.kitti) {
        out << "KITTI devkit metric (segments every " << o.kitti_step << " frames):\n";
        char line[160];
        std::snprintf(line, sizeof line, "  %10s %10s %14s %18s\n", "length m", "segments", "trans err %",
                      "rot err deg/100m");
        out << line;
        for (const KittiSegmentStats& s : report.kitti->per_length) {
            std::snprintf(line, sizeof line, "  %10g %10zu %14.4f %18.4f\n", s.length_m, s.segments,
                          s.translation_percent, s.rotation_deg_per_100m);
            out << line;
        }
        std::snprintf(line, sizeof line, "  %10s %10zu %14.4f %18.4f\n", "average", report.kitti->segments,
                      report.kitti->translation_percent, report.kitti->rotation_deg_per_100m);
        out << line;
    } else {
        out << "KITTI devkit metric: not computed (" << report.kitti_note << ")\n";
    }
    return out.str();
}

nlohmann::json to_json(const EvalReport& report) {
    const EvalOptions& o = report.options;
    nlohmann::json j;
    j["options"] = {
        {"associate_by", o.associate_by == AssociateBy::time ? "time" : "index"},
        {"max_time_diff_s", o.max_time_diff_s},
        {"align", std::string(align_mode_name(o.align))},
        {"align_first", o.align_first},
        {"rpe",
         {{"delta", o.rpe.delta},
          {"unit", std::string(delta_unit_name(o.rpe.unit))},
          {"all_pairs", o.rpe.all_pairs},
          {"pairs_from_reference", o.rpe.pairs_from_reference},
          {"relative_tolerance", o.rpe.relative_tolerance}}},
        {"kitti_lengths_m", o.kitti_lengths_m},
        {"kitti_step", o.kitti_step},
    };
    j["poses"] = {{"reference", report.ref_poses}, {"estimate", report.est_poses}, {"paired", report.pairs}};
    j["coverage"] = report.coverage;
    j["reference_path_length_m"] = report.ref_path_length_m;
    nlohmann::json rotation = nlohmann::json::array();
    for (int r = 0; r < 3; ++r)
        rotation.push_back(
            {report.alignment.R_ref_est(r, 0), report.alignment.R_ref_est(r, 1), report.alignment.R_ref_est(r, 2)});
    j["alignment"] = {
        {"scale", report.alignment.scale},
        {"rotation", rotation},
        {"translation_m",
         {report.alignment.t_ref_est.x(), report.alignment.t_ref_est.y(), report.alignment.t_ref_est.z()}}};
    j["ape"] = {{"translation_m", stats_json(report.ape_translation_m)},
                {"rotation_deg", stats_json(report.ape_rotation_deg)}};
    j["rpe"] = {{"translation_m", stats_json(report.rpe_translation_m)},
                {"rotation_deg", stats_json(report.rpe_rotation_deg)}};
    if (report.kitti) {
        nlohmann::json lengths = nlohmann::json::array();
        for (const KittiSegmentStats& s : report.kitti->per_length)
            lengths.push_back({{"length_m", s.length_m},
                               {"segments", s.segments},
                               {"translation_percent", s.translation_percent},
                               {"rotation_deg_per_100m", s.rotation_deg_per_100m}});
        j["kitti"] = {{"segments", report.kitti->segments},
                      {"translation_percent", report.kitti->translation_percent},
                      {"rotation_deg_per_100m", report.kitti->rotation_deg_per_100m},
                      {"per_length", lengths}};
    } else {
        j["kitti"] = nullptr;
        j["kitti_note"] = report.kitti_note;
    }
    return j;
}

}  // namespace kuupvo::eval
