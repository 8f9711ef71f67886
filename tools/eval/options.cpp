#include "tools/eval/options.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>

#include "common/log.hpp"

namespace kuupvo::eval {
namespace {

template <class T>
Status parse_value(const std::string& flag, const std::string& text, T& out) {
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
    if (ec != std::errc() || end != text.data() + text.size() || text.empty())
        return make_error(log::str(flag, ": '", text, "' is not a number"));
    if constexpr (std::is_floating_point_v<T>) {
        if (!std::isfinite(out)) return make_error(log::str(flag, ": '", text, "' is not finite"));
    }
    return {};
}

Status parse_lengths(const std::string& flag, const std::string& text, std::vector<double>& out) {
    out.clear();
    std::size_t pos = 0;
    while (pos <= text.size()) {
        const std::size_t comma = std::min(text.find(',', pos), text.size());
        double length = 0;
        if (Status s = parse_value(flag, text.substr(pos, comma - pos), length); !s) return s;
        if (!(length > 0)) return make_error(log::str(flag, ": length ", length, " is not positive"));
        out.push_back(length);
        pos = comma + 1;
    }
    return {};
}

}  // namespace

std::string usage() {
    return R"(kuupvo-eval: accuracy of an estimated trajectory against a reference (metrics as evo 1.38.1 and the KITTI
odometry devkit define them)

usage: kuupvo-eval --ref REF --est EST [options]

input
  --ref FILE             reference trajectory (ground truth); a FILE ending in .lcmlog is an LCM log whose
                         VO_POSE messages are read (e.g. a kuupvo-record recording's vo.lcmlog)
  --est FILE             estimated trajectory (also a .lcmlog)
  --format F             tum | kitti | euroc for both files (default tum); euroc, as in evo, means a EuRoC csv
                         reference (state_groundtruth_estimate0/data.csv) and a TUM estimate
  --ref-format F         format of the reference alone (overrides --format)
  --est-format F         format of the estimate alone (overrides --format)
  --ref-times FILE       times file (one time in s per line) for a KITTI reference
  --est-times FILE       times file for a KITTI estimate
association
  --associate A          time | index (default: time when both have timestamps, else index)
  --max-diff S           largest time difference of a pair in seconds (default 0.01, as evo)
alignment (applied before every metric; evo's -a is se3, -as is sim3, --align_origin is origin)
  --align M              none | se3 | sim3 | origin (default none); origin maps the first estimate pose onto the
                         first reference pose, for paths of a few centimetres (a turn in place)
  --align-first N        align on the first N pairs only (default: all)
relative pose error
  --rpe-delta D          pair spacing (default 1)
  --rpe-unit U           frames | m (default frames)
  --rpe-all-pairs        every start pose instead of consecutive pairs
  --rpe-pairs-from-ref   measure the metres along the reference (default: along the estimate, as evo)
  --rpe-tolerance R      with --rpe-all-pairs and m: accept path lengths within R * D (default 0.1)
KITTI devkit metric
  --kitti-lengths L,...  segment lengths in metres (default 100,200,300,400,500,600,700,800; e.g. 5,10,20,40
                         for short sequences)
  --kitti-step N         frames between segment starts (default 10, as the devkit)
output
  --json FILE            every number as JSON
  --plot FILE.png        top and side view of the aligned estimate over the reference (needs python3-matplotlib)
  --help                 this text

The table gives APE (translation m, rotation deg), RPE (translation m, rotation deg) with rmse, mean, median, std,
min, max; the KITTI metric (translational error %, rotational error deg/100 m); and the coverage: the share of
reference poses that have a paired estimate (meaningful when the reference is sampled at the estimate's frame
times, as KITTI poses.txt or ground truth resampled at camera times).
)";
}

Result<CommandLine> parse_command_line(const std::vector<std::string>& args) {
    CommandLine cl;
    bool format_given = false, ref_format_given = false, est_format_given = false;
    TrajectoryFormat format = TrajectoryFormat::tum;
    for (std::size_t i = 0; i < args.size(); ++i) {
        const std::string& flag = args[i];
        if (flag == "--help" || flag == "-h") {
            cl.help = true;
            return cl;
        }
        static const char* const kSwitches[] = {"--rpe-all-pairs", "--rpe-pairs-from-ref"};
        bool is_switch = false;
        for (const char* s : kSwitches) is_switch = is_switch || flag == s;
        if (is_switch) {
            if (flag == "--rpe-all-pairs") cl.eval.rpe.all_pairs = true;
            if (flag == "--rpe-pairs-from-ref") cl.eval.rpe.pairs_from_reference = true;
            continue;
        }
        if (flag.rfind("--", 0) != 0) return make_error(log::str("unexpected argument '", flag, "' (see --help)"));
        if (i + 1 >= args.size()) return make_error(flag + ": missing value");
        const std::string& value = args[++i];
        const auto format_of = [&](TrajectoryFormat& out) -> Status {
            const auto parsed = parse_format(value);
            if (!parsed) return make_error(log::str(flag, ": '", value, "' is not tum, kitti or euroc"));
            out = *parsed;
            return {};
        };
        Status status;
        if (flag == "--ref") {
            cl.ref_file = value;
        } else if (flag == "--est") {
            cl.est_file = value;
        } else if (flag == "--format") {
            status = format_of(format);
            format_given = true;
        } else if (flag == "--ref-format") {
            status = format_of(cl.ref_format);
            ref_format_given = true;
        } else if (flag == "--est-format") {
            status = format_of(cl.est_format);
            est_format_given = true;
        } else if (flag == "--ref-times") {
            cl.ref_times_file = value;
        } else if (flag == "--est-times") {
            cl.est_times_file = value;
        } else if (flag == "--associate") {
            if (value != "time" && value != "index")
                return make_error(log::str(flag, ": '", value, "' is not time or index"));
            cl.eval.associate_by = value == "time" ? AssociateBy::time : AssociateBy::index;
            cl.associate_set = true;
        } else if (flag == "--max-diff") {
            status = parse_value(flag, value, cl.eval.max_time_diff_s);
            if (status && cl.eval.max_time_diff_s < 0) status = make_error(flag + ": must not be negative");
        } else if (flag == "--align") {
            if (value == "none")
                cl.eval.align = AlignMode::none;
            else if (value == "se3")
                cl.eval.align = AlignMode::se3;
            else if (value == "sim3")
                cl.eval.align = AlignMode::sim3;
            else if (value == "origin")
                cl.eval.align = AlignMode::origin;
            else
                return make_error(log::str(flag, ": '", value, "' is not none, se3, sim3 or origin"));
        } else if (flag == "--align-first") {
            status = parse_value(flag, value, cl.eval.align_first);
            if (status && cl.eval.align_first < 3) status = make_error(flag + ": needs at least 3 pairs");
        } else if (flag == "--rpe-delta") {
            status = parse_value(flag, value, cl.eval.rpe.delta);
        } else if (flag == "--rpe-unit") {
            if (value == "frames" || value == "f")
                cl.eval.rpe.unit = DeltaUnit::frames;
            else if (value == "m")
                cl.eval.rpe.unit = DeltaUnit::metres;
            else
                return make_error(log::str(flag, ": '", value, "' is not frames or m"));
        } else if (flag == "--rpe-tolerance") {
            status = parse_value(flag, value, cl.eval.rpe.relative_tolerance);
            if (status && cl.eval.rpe.relative_tolerance < 0) status = make_error(flag + ": must not be negative");
        } else if (flag == "--kitti-lengths") {
            status = parse_lengths(flag, value, cl.eval.kitti_lengths_m);
        } else if (flag == "--kitti-step") {
            status = parse_value(flag, value, cl.eval.kitti_step);
            if (status && cl.eval.kitti_step < 1) status = make_error(flag + ": must be at least 1");
        } else if (flag == "--json") {
            cl.json_file = value;
        } else if (flag == "--plot") {
            cl.plot_file = value;
        } else {
            return make_error(log::str("unknown flag '", flag, "' (see --help)"));
        }
        if (!status) return status.error();
    }
    if (cl.ref_file.empty() || cl.est_file.empty()) return make_error("--ref and --est are required (see --help)");
    if (format_given) {
        // As evo's "euroc" mode: the ground truth is the EuRoC csv, the estimate a TUM file.
        if (!ref_format_given) cl.ref_format = format;
        if (!est_format_given) cl.est_format = format == TrajectoryFormat::euroc ? TrajectoryFormat::tum : format;
    }
    if (!cl.ref_times_file.empty() && cl.ref_format != TrajectoryFormat::kitti)
        return make_error("--ref-times is only for a KITTI reference");
    if (!cl.est_times_file.empty() && cl.est_format != TrajectoryFormat::kitti)
        return make_error("--est-times is only for a KITTI estimate");
    return cl;
}

}  // namespace kuupvo::eval
