#include "tools/eval/metrics.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numeric>

#include "common/log.hpp"

namespace kuupvo::eval {
namespace {

constexpr double kDegPerRad = 180.0 / M_PI;

/// Rotation angle of a relative pose in degrees.
double angle_deg(const Pose& E) { return E.rotation_angle() * kDegPerRad; }

/// Cumulative path length at each pose, metres (0 at the first).
std::vector<double> path_distances(const Trajectory& trajectory) {
    std::vector<double> distances(trajectory.size(), 0.0);
    for (std::size_t i = 1; i < trajectory.size(); ++i)
        distances[i] =
            distances[i - 1] + (trajectory.poses[i].translation() - trajectory.poses[i - 1].translation()).norm();
    return distances;
}

}  // namespace

ErrorStats statistics(std::vector<double> errors) {
    ErrorStats s;
    s.count = errors.size();
    if (errors.empty()) return s;
    const double n = static_cast<double>(errors.size());
    for (double e : errors) s.sse += e * e;
    s.mean = std::accumulate(errors.begin(), errors.end(), 0.0) / n;
    s.rmse = std::sqrt(s.sse / n);
    double squared_deviation = 0;
    for (double e : errors) squared_deviation += (e - s.mean) * (e - s.mean);
    s.std = std::sqrt(squared_deviation / n);
    std::sort(errors.begin(), errors.end());
    s.min = errors.front();
    s.max = errors.back();
    const std::size_t mid = errors.size() / 2;
    s.median = errors.size() % 2 ? errors[mid] : 0.5 * (errors[mid - 1] + errors[mid]);
    return s;
}

std::vector<double> ape_translation(const Trajectory& ref, const Trajectory& est) {
    assert(ref.size() == est.size());
    std::vector<double> errors(ref.size());
    for (std::size_t i = 0; i < ref.size(); ++i)
        errors[i] = (est.poses[i].translation() - ref.poses[i].translation()).norm();
    return errors;
}

std::vector<double> ape_rotation_deg(const Trajectory& ref, const Trajectory& est) {
    assert(ref.size() == est.size());
    std::vector<double> errors(ref.size());
    for (std::size_t i = 0; i < ref.size(); ++i) errors[i] = angle_deg(ref.poses[i].inverse() * est.poses[i]);
    return errors;
}

std::string_view delta_unit_name(DeltaUnit unit) { return unit == DeltaUnit::frames ? "frames" : "m"; }

Result<std::vector<std::pair<std::size_t, std::size_t>>> rpe_pairs(const Trajectory& ref, const Trajectory& est,
                                                                   const RpeOptions& options) {
    std::vector<std::pair<std::size_t, std::size_t>> pairs;
    const std::size_t n = ref.size();
    if (options.unit == DeltaUnit::frames) {
        if (!(options.delta >= 1) || options.delta != std::floor(options.delta))
            return make_error(log::str("RPE delta ", options.delta, " frames is not a whole number >= 1"));
        const auto delta = static_cast<std::size_t>(options.delta);
        if (options.all_pairs) {
            for (std::size_t i = 0; i + delta < n; ++i) pairs.emplace_back(i, i + delta);
        } else {
            for (std::size_t i = 0; i + delta < n; i += delta) pairs.emplace_back(i, i + delta);
        }
    } else {
        if (!(options.delta > 0)) return make_error(log::str("RPE delta ", options.delta, " m is not positive"));
        if (options.all_pairs) {
            const std::vector<double> distances = path_distances(options.pairs_from_reference ? ref : est);
            // For each start, the later pose whose path distance is nearest to delta, if within the tolerance.
            const double tolerance = options.relative_tolerance * options.delta;
            for (std::size_t i = 0; i + 1 < n; ++i) {
                std::size_t best = i + 1;
                for (std::size_t j = i + 1; j < n; ++j)
                    if (std::abs(distances[j] - distances[i] - options.delta) <
                        std::abs(distances[best] - distances[i] - options.delta))
                        best = j;
                if (std::abs(distances[best] - distances[i] - options.delta) <= tolerance) pairs.emplace_back(i, best);
            }
        } else {
            // Consecutive: a new pair ends each time the path since the last end reaches delta. The path is summed
            // afresh from each end, as evo does, so that the same pose closes the pair.
            const Trajectory& along = options.pairs_from_reference ? ref : est;
            std::size_t last = 0;
            double path = 0;
            for (std::size_t i = 1; i < n; ++i) {
                path += (along.poses[i].translation() - along.poses[i - 1].translation()).norm();
                if (path >= options.delta) {
                    pairs.emplace_back(last, i);
                    last = i;
                    path = 0;
                }
            }
        }
    }
    if (pairs.empty())
        return make_error(log::str("RPE delta ", options.delta, " ", delta_unit_name(options.unit),
                                   " gives no pose pair over ", n, " poses (try a smaller delta)"));
    return pairs;
}

Result<RpeErrors> rpe(const Trajectory& ref, const Trajectory& est, const RpeOptions& options) {
    assert(ref.size() == est.size());
    auto pairs = rpe_pairs(ref, est, options);
    if (!pairs) return pairs.error();
    RpeErrors errors;
    for (const auto& [i, j] : *pairs) {
        const Pose Q_rel = ref.poses[i].inverse() * ref.poses[j];
        const Pose P_rel = est.poses[i].inverse() * est.poses[j];
        const Pose E = Q_rel.inverse() * P_rel;
        errors.translation.push_back(E.translation().norm());
        errors.rotation_deg.push_back(angle_deg(E));
    }
    return errors;
}

std::vector<double> kitti_standard_lengths() { return {100, 200, 300, 400, 500, 600, 700, 800}; }

Result<KittiResult> kitti_metric(const Trajectory& ref, const Trajectory& est, const std::vector<double>& lengths_m,
                                 std::size_t step) {
    assert(ref.size() == est.size());
    if (lengths_m.empty()) return make_error("KITTI metric: no segment lengths given");
    if (step == 0) return make_error("KITTI metric: step must be at least 1 frame");
    for (double length : lengths_m)
        if (!(length > 0)) return make_error(log::str("KITTI metric: segment length ", length, " m is not positive"));
    const std::vector<double> distances = path_distances(ref);
    KittiResult result;
    double translation_sum = 0, rotation_sum = 0;
    for (double length : lengths_m) {
        KittiSegmentStats stats;
        stats.length_m = length;
        double t_sum = 0, r_sum = 0;
        for (std::size_t first = 0; first < ref.size(); first += step) {
            const auto last_it = std::upper_bound(distances.begin() + static_cast<std::ptrdiff_t>(first),
                                                  distances.end(), distances[first] + length);
            if (last_it == distances.end()) continue;
            const std::size_t last = static_cast<std::size_t>(last_it - distances.begin());
            const Pose delta_ref = ref.poses[first].inverse() * ref.poses[last];
            const Pose delta_est = est.poses[first].inverse() * est.poses[last];
            const Pose E = delta_est.inverse() * delta_ref;
            t_sum += E.translation().norm() / length;
            r_sum += E.rotation_angle() / length;
            ++stats.segments;
        }
        if (stats.segments == 0) continue;
        stats.translation_percent = 100.0 * t_sum / static_cast<double>(stats.segments);
        stats.rotation_deg_per_100m = 100.0 * kDegPerRad * r_sum / static_cast<double>(stats.segments);
        translation_sum += t_sum;
        rotation_sum += r_sum;
        result.segments += stats.segments;
        result.per_length.push_back(stats);
    }
    if (result.segments == 0)
        return make_error(log::str("KITTI metric: the reference path (", distances.back(),
                                   " m) is shorter than every segment length"));
    result.translation_percent = 100.0 * translation_sum / static_cast<double>(result.segments);
    result.rotation_deg_per_100m = 100.0 * kDegPerRad * rotation_sum / static_cast<double>(result.segments);
    return result;
}

}  // namespace kuupvo::eval
