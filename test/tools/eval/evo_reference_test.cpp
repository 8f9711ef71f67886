// Every command of evo-testdata/reference_results_evo_v1.38.1.txt, reproduced with kuupvo's metrics: the file is
// parsed here (command line and printed statistics), so a command added there is checked too.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "common/trajectory/trajectory_io.hpp"
#include "test/support/data.hpp"
#include "tools/eval/evaluation.hpp"

using namespace kuupvo;

namespace {

struct ReferenceRun {
    std::vector<std::string> command;  // evo_ape|evo_rpe, format, ref, est, flags...
    std::map<std::string, double> stats;
};

std::vector<ReferenceRun> read_reference_runs(const std::string& file) {
    std::ifstream in(file);
    std::vector<ReferenceRun> runs;
    std::string line;
    while (std::getline(in, line)) {
        if (line.rfind("### $ ", 0) == 0) {
            runs.emplace_back();
            std::istringstream words(line.substr(6));
            for (std::string w; words >> w;) runs.back().command.push_back(w);
            continue;
        }
        std::istringstream words(line);
        std::string name;
        double value = 0;
        if (!runs.empty() && words >> name >> value && words.eof()) runs.back().stats[name] = value;
    }
    return runs;
}

bool has_flag(const std::vector<std::string>& command, const std::string& flag) {
    return std::find(command.begin(), command.end(), flag) != command.end();
}

std::string flag_value(const std::vector<std::string>& command, const std::string& flag) {
    const auto it = std::find(command.begin(), command.end(), flag);
    return it != command.end() && it + 1 != command.end() ? *(it + 1) : "";
}

/// The statistics evo printed for one command, computed by kuupvo.
eval::ErrorStats kuupvo_stats(const ReferenceRun& run, const std::string& dir) {
    const std::vector<std::string>& c = run.command;
    const std::string& format = c[1];
    const auto ref =
        format == "euroc" ? read_euroc_csv(dir + c[2]) : read_trajectory(dir + c[2], *parse_format(format));
    const auto est = read_trajectory(dir + c[3], format == "kitti" ? TrajectoryFormat::kitti : TrajectoryFormat::tum);
    REQUIRE_MESSAGE(ref.ok(), ref.message());
    REQUIRE_MESSAGE(est.ok(), est.message());

    eval::EvalOptions options;
    options.associate_by = format == "kitti" ? eval::AssociateBy::index : eval::AssociateBy::time;
    options.align = has_flag(c, "-as")  ? eval::AlignMode::sim3
                    : has_flag(c, "-a") ? eval::AlignMode::se3
                                        : eval::AlignMode::none;
    if (c[0] == "evo_rpe") {
        options.rpe.delta = std::stod(flag_value(c, "--delta"));
        options.rpe.unit = flag_value(c, "--delta_unit") == "m" ? eval::DeltaUnit::metres : eval::DeltaUnit::frames;
    }
    const auto report = eval::evaluate(*ref, *est, options);
    REQUIRE_MESSAGE(report.ok(), report.message());
    if (c[0] == "evo_ape") return report->ape_translation_m;
    return flag_value(c, "-r") == "angle_deg" ? report->rpe_rotation_deg : report->rpe_translation_m;
}

}  // namespace

TEST_CASE("eval: every command of evo 1.38.1's reference results is reproduced" *
          doctest::skip(!test::has_data("evo-testdata"))) {
    const std::string dir = test::data_path("evo-testdata") + "/";
    const std::vector<ReferenceRun> runs = read_reference_runs(dir + "reference_results_evo_v1.38.1.txt");
    REQUIRE(runs.size() == 12);
    for (const ReferenceRun& run : runs) {
        std::string command;
        for (const std::string& w : run.command) command += w + " ";
        CAPTURE(command);
        REQUIRE(run.command.size() >= 4);
        REQUIRE(run.stats.size() == 7);
        const eval::ErrorStats ours = kuupvo_stats(run, dir);
        const std::map<std::string, double> computed = {{"max", ours.max}, {"mean", ours.mean}, {"median", ours.median},
                                                        {"min", ours.min}, {"rmse", ours.rmse}, {"sse", ours.sse},
                                                        {"std", ours.std}};
        for (const auto& [name, expected] : run.stats) {
            CAPTURE(name);
            // 1e-4 relative, but never tighter than the 6 decimals evo printed (half a unit in the last place).
            const double tolerance = std::max(1e-4 * std::abs(expected), 0.5e-6);
            CHECK(std::abs(computed.at(name) - expected) <= tolerance);
        }
    }
}

TEST_CASE("eval: evo's stored result files for KITTI 00 (older evo) agree where the definition did not change" *
          doctest::skip(!test::has_data("evo-testdata"))) {
    // res_files/{orb,sptam}_ape.zip stats.json, as listed in PROVENANCE.md (SE(3) alignment).
    const std::string dir = test::data_path("evo-testdata") + "/";
    const auto ref = read_kitti(dir + "KITTI_00_gt.txt");
    REQUIRE(ref.ok());
    eval::EvalOptions options;
    options.associate_by = eval::AssociateBy::index;
    options.align = eval::AlignMode::se3;
    const auto orb = read_kitti(dir + "KITTI_00_ORB.txt");
    REQUIRE(orb.ok());
    const auto orb_report = eval::evaluate(*ref, *orb, options);
    REQUIRE(orb_report.ok());
    CHECK(orb_report->ape_translation_m.rmse == doctest::Approx(1.30345).epsilon(1e-5));
    CHECK(orb_report->ape_translation_m.median == doctest::Approx(1.06562).epsilon(1e-5));
    CHECK(orb_report->ape_translation_m.std == doctest::Approx(0.60028).epsilon(1e-4));
    const auto sptam = read_kitti(dir + "KITTI_00_SPTAM.txt");
    REQUIRE(sptam.ok());
    const auto sptam_report = eval::evaluate(*ref, *sptam, options);
    REQUIRE(sptam_report.ok());
    CHECK(sptam_report->ape_translation_m.rmse == doctest::Approx(3.73849).epsilon(1e-5));
    CHECK(sptam_report->ape_translation_m.max == doctest::Approx(7.76898).epsilon(1e-5));
    CHECK(sptam_report->coverage == 1.0);

    // The KITTI devkit metric of ORB-SLAM2 (stereo) on sequence 00: its paper reports 0.70 % and 0.25 deg/100 m.
    REQUIRE(orb_report->kitti.has_value());
    CHECK(orb_report->kitti->per_length.size() == 8);
    CHECK(orb_report->kitti->translation_percent == doctest::Approx(0.70).epsilon(0.01));
    CHECK(orb_report->kitti->rotation_deg_per_100m == doctest::Approx(0.25).epsilon(0.02));
}

TEST_CASE("eval: evo's older stored RPE over 10 m differs only by the first pair, as PROVENANCE.md explains" *
          doctest::skip(!test::has_data("evo-testdata"))) {
    // res_files/orb_rpe.zip (an older evo): rmse 0.226261 m. evo 1.38.1 always starts the first pair at pose 0
    // (0.236763 m, checked above); the older one started at the first pose 10 m along, so it lacks that pair.
    const std::string dir = test::data_path("evo-testdata") + "/";
    const auto ref = read_kitti(dir + "KITTI_00_gt.txt");
    const auto est = read_kitti(dir + "KITTI_00_ORB.txt");
    REQUIRE(ref.ok());
    REQUIRE(est.ok());
    eval::RpeOptions options;
    options.delta = 10;
    options.unit = eval::DeltaUnit::metres;
    const auto errors = eval::rpe(*ref, *est, options);
    REQUIRE(errors.ok());
    CHECK(eval::statistics(errors->translation).rmse == doctest::Approx(0.236763).epsilon(1e-5));
    const std::vector<double> without_first(errors->translation.begin() + 1, errors->translation.end());
    const eval::ErrorStats old = eval::statistics(without_first);
    CHECK(old.count == 353);
    CHECK(old.rmse == doctest::Approx(0.22626134).epsilon(1e-5));
    CHECK(old.max == doctest::Approx(1.27220908).epsilon(1e-5));
    CHECK(old.median == doctest::Approx(0.13848433).epsilon(1e-5));
}

TEST_CASE("eval: origin alignment gives evo 1.38.1's --align_origin figures on freiburg1_xyz" *
          doctest::skip(!test::has_data("evo-testdata"))) {
    // evo_ape tum freiburg1_xyz-groundtruth.txt freiburg1_xyz-rgbdslam.txt --align_origin (and -r angle_deg), run
    // with evo 1.38.1: translation rmse 0.019368 m, max 0.042177 m; rotation rmse 0.691019 deg, max 1.758755 deg.
    const std::string dir = test::data_path("evo-testdata") + "/";
    const auto ref = read_tum(dir + "freiburg1_xyz-groundtruth.txt");
    const auto est = read_tum(dir + "freiburg1_xyz-rgbdslam.txt");
    REQUIRE(ref.ok());
    REQUIRE(est.ok());
    eval::EvalOptions options;
    options.align = eval::AlignMode::origin;
    const auto report = eval::evaluate(*ref, *est, options);
    REQUIRE(report.ok());
    CHECK(report->ape_translation_m.rmse == doctest::Approx(0.019368).epsilon(1e-4));
    CHECK(report->ape_translation_m.max == doctest::Approx(0.042177).epsilon(1e-4));
    CHECK(report->ape_rotation_deg.rmse == doctest::Approx(0.691019).epsilon(1e-4));
    CHECK(report->ape_rotation_deg.max == doctest::Approx(1.758755).epsilon(1e-4));
    // The first paired pose is mapped exactly onto the reference's.
    CHECK(report->ape_translation_m.min == doctest::Approx(0.0).epsilon(1e-12));
}

TEST_CASE("eval: origin alignment of an empty estimate is an error") {
    Trajectory ref;
    ref.poses.push_back(Pose());
    ref.stamps.push_back(Timestamp{0});
    CHECK_FALSE(eval::origin_alignment(Trajectory{}, ref).ok());
    CHECK(eval::origin_alignment(ref, ref).ok());
}
