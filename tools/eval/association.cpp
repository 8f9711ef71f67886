#include "tools/eval/association.hpp"

#include <algorithm>
#include <limits>

#include "common/log.hpp"

namespace kuupvo::eval {
namespace {

/// A stamp as the double nearest to its value in seconds: the number evo (numpy) holds after parsing the same
/// text, so that nearest-stamp decisions, ties included, come out as evo's. The long double division keeps the
/// nanoseconds exact before the one rounding to double.
double seconds_as_parsed(Timestamp t) { return static_cast<double>(static_cast<long double>(t.ns) / 1e9L); }

/// Index into `stamps` (non-decreasing) nearest to `t` within `max_diff`, or -1. As evo's binary search: the first
/// stamp after t wins only when strictly nearer than the last stamp at or before t.
std::ptrdiff_t nearest_within(const std::vector<double>& stamps, double t, double max_diff) {
    const auto after = std::upper_bound(stamps.begin(), stamps.end(), t);
    const double diff_after = after == stamps.end() ? std::numeric_limits<double>::infinity() : *after - t;
    const double diff_before =
        after == stamps.begin() ? std::numeric_limits<double>::infinity() : t - *std::prev(after);
    if (diff_after <= max_diff && diff_after < diff_before) return after - stamps.begin();
    if (diff_before <= max_diff && diff_before <= diff_after) return std::prev(after) - stamps.begin();
    return -1;
}

std::vector<double> seconds_of(const std::vector<Timestamp>& stamps) {
    std::vector<double> seconds(stamps.size());
    std::transform(stamps.begin(), stamps.end(), seconds.begin(), seconds_as_parsed);
    return seconds;
}

}  // namespace

Result<Association> associate_by_time(const Trajectory& ref, const Trajectory& est, double max_diff_s) {
    if (!ref.has_stamps() || !est.has_stamps())
        return make_error(
            "association by time needs timestamps in both trajectories (use index association, or "
            "give KITTI files their times file)");
    if (!(max_diff_s >= 0)) return make_error(log::str("maximum time difference ", max_diff_s, " s is negative"));
    // As evo: walk the trajectory with fewer poses so that none of its poses is lost.
    const bool ref_is_longer = ref.size() > est.size();
    const std::vector<double> walked = seconds_of(ref_is_longer ? est.stamps : ref.stamps);
    const std::vector<double> searched = seconds_of(ref_is_longer ? ref.stamps : est.stamps);
    Association association;
    for (std::size_t i = 0; i < walked.size(); ++i) {
        const std::ptrdiff_t j = nearest_within(searched, walked[i], max_diff_s);
        if (j < 0) continue;
        association.ref_index.push_back(ref_is_longer ? static_cast<std::size_t>(j) : i);
        association.est_index.push_back(ref_is_longer ? i : static_cast<std::size_t>(j));
    }
    if (association.size() == 0)
        return make_error(log::str("no timestamps of the estimate (", est.stamps.front().seconds(), " .. ",
                                   est.stamps.back().seconds(), " s) are within ", max_diff_s,
                                   " s of the reference's (", ref.stamps.front().seconds(), " .. ",
                                   ref.stamps.back().seconds(), " s)"));
    return association;
}

Result<Association> associate_by_index(const Trajectory& ref, const Trajectory& est) {
    if (ref.size() != est.size())
        return make_error(log::str("association by index needs equally long trajectories, but the reference has ",
                                   ref.size(), " poses and the estimate ", est.size()));
    Association association;
    for (std::size_t i = 0; i < ref.size(); ++i) {
        association.ref_index.push_back(i);
        association.est_index.push_back(i);
    }
    return association;
}

TrajectoryPair paired(const Trajectory& ref, const Trajectory& est, const Association& association) {
    TrajectoryPair pair;
    for (std::size_t k = 0; k < association.size(); ++k) {
        const std::size_t r = association.ref_index[k], e = association.est_index[k];
        pair.ref.poses.push_back(ref.poses[r]);
        pair.est.poses.push_back(est.poses[e]);
        if (ref.has_stamps()) pair.ref.stamps.push_back(ref.stamps[r]);
        if (est.has_stamps()) pair.est.stamps.push_back(est.stamps[e]);
    }
    return pair;
}

double coverage(const Association& association, std::size_t ref_size) {
    if (ref_size == 0) return 0.0;
    std::vector<bool> covered(ref_size, false);
    for (std::size_t r : association.ref_index) covered[r] = true;
    return static_cast<double>(std::count(covered.begin(), covered.end(), true)) / static_cast<double>(ref_size);
}

}  // namespace kuupvo::eval
