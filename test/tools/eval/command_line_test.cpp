#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>

#include "test/support/data.hpp"
#include "tools/eval/options.hpp"
#include "tools/eval/plot.hpp"

using namespace kuupvo;
using namespace kuupvo::eval;

namespace {
std::string error_of(const std::vector<std::string>& args) {
    const auto result = parse_command_line(args);
    return result.ok() ? "" : result.message();
}
}  // namespace

TEST_CASE("eval command line: the issue's flags") {
    const auto cl = parse_command_line(
        {"--ref",           "gt.csv",     "--est",         "vo.txt", "--format", "euroc",    "--align", "sim3",
         "--rpe-delta",     "10",         "--rpe-unit",    "m",      "--json",   "out.json", "--plot",  "out.png",
         "--kitti-lengths", "5,10,20,40", "--align-first", "100"});
    REQUIRE(cl.ok());
    CHECK(cl->ref_file == "gt.csv");
    CHECK(cl->ref_format == TrajectoryFormat::euroc);
    CHECK(cl->est_format == TrajectoryFormat::tum);  // evo's euroc mode: csv ground truth, TUM estimate
    CHECK(cl->eval.align == AlignMode::sim3);
    CHECK(cl->eval.align_first == 100);
    CHECK(cl->eval.rpe.delta == 10);
    CHECK(cl->eval.rpe.unit == DeltaUnit::metres);
    CHECK(cl->eval.kitti_lengths_m == std::vector<double>{5, 10, 20, 40});
    CHECK(cl->json_file == "out.json");
    CHECK(cl->plot_file == "out.png");
    CHECK_FALSE(cl->associate_set);

    const auto defaults = parse_command_line({"--ref", "a", "--est", "b"});
    REQUIRE(defaults.ok());
    CHECK(defaults->eval.align == AlignMode::none);
    CHECK(defaults->eval.max_time_diff_s == 0.01);
    CHECK(defaults->eval.rpe.delta == 1);
    CHECK(defaults->eval.kitti_lengths_m == kitti_standard_lengths());

    CHECK(parse_command_line({"--help"})->help);
    CHECK(usage().find("--rpe-unit") != std::string::npos);
}

TEST_CASE("eval command line: bad arguments are errors naming the flag") {
    CHECK(error_of({"--est", "b"}).find("--ref and --est are required") != std::string::npos);
    CHECK(error_of({"--ref", "a", "--est", "b", "--frobnicate", "1"}).find("unknown flag '--frobnicate'") !=
          std::string::npos);
    CHECK(error_of({"--ref", "a", "--est"}).find("--est: missing value") != std::string::npos);
    CHECK(error_of({"--ref", "a", "--est", "b", "--format", "csv"}).find("--format: 'csv' is not") !=
          std::string::npos);
    CHECK(error_of({"--ref", "a", "--est", "b", "--align", "sim4"}).find("--align: 'sim4'") != std::string::npos);
    CHECK(error_of({"--ref", "a", "--est", "b", "--max-diff", "0.01s"}).find("--max-diff: '0.01s' is not a number") !=
          std::string::npos);
    CHECK(error_of({"--ref", "a", "--est", "b", "--max-diff", "-1"}).find("must not be negative") != std::string::npos);
    CHECK(error_of({"--ref", "a", "--est", "b", "--kitti-lengths", "5,,10"}).find("--kitti-lengths") !=
          std::string::npos);
    CHECK(error_of({"--ref", "a", "--est", "b", "--kitti-lengths", "5,-10"}).find("not positive") != std::string::npos);
    CHECK(error_of({"--ref", "a", "--est", "b", "--ref-times", "t.txt"}).find("only for a KITTI reference") !=
          std::string::npos);
    CHECK(error_of({"--ref", "a", "--est", "b", "extra"}).find("unexpected argument 'extra'") != std::string::npos);
}

TEST_CASE("eval plot: the script is found from the build tree and draws a PNG") {
    // The tests run from the repository root, where the build puts its binaries under build*/bin.
    const std::string bin_dir = (std::filesystem::current_path() / "build" / "bin").string();
    const auto script = find_plot_script(bin_dir);
    REQUIRE_MESSAGE(script.ok(), script.message());
    CHECK(find_plot_script("/nonexistent/bin").message().find("not found; tried") != std::string::npos);

    Trajectory ref;
    for (int i = 0; i < 30; ++i) {
        ref.poses.emplace_back(Eigen::Quaterniond::Identity(), Eigen::Vector3d(i, 0.1 * i * i, 0.01 * i));
        ref.stamps.push_back(Timestamp::from_seconds(i));
    }
    Trajectory est = ref;
    for (Pose& T : est.poses) T = Pose(T.rotation(), T.translation() + Eigen::Vector3d(0, 0.2, 0));
    EvalOptions options;
    options.align = AlignMode::se3;
    options.kitti_lengths_m = {5};
    const auto report = evaluate(ref, est, options);
    REQUIRE(report.ok());

    const test::TempDir dir;
    const Status drawn = write_plot(*report, dir.file("plot.png"), *script, "synthetic");
    REQUIRE_MESSAGE(drawn.ok(), drawn.message());
    std::ifstream png(dir.file("plot.png"), std::ios::binary);
    char magic[4] = {};
    png.read(magic, 4);
    CHECK(std::string(magic + 1, 3) == "PNG");
    CHECK(std::filesystem::file_size(dir.file("plot.png")) > 10000);
    CHECK_FALSE(std::filesystem::exists(dir.file("plot.png.plot-data.json")));
}
