// make bench's scripts end to end on a small study: KITTI only, ORB and a front-end name the build does not know,
// one scale, two repetitions. The assertions are on what the report holds and how it was aggregated, never on times.
#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "test/support/child_process.hpp"
#include "test/support/data.hpp"

namespace fs = std::filesystem;
using kuupvo::test::read_text;

namespace {
const bool kHaveKitti = kuupvo::test::has_data("kitti-mini-straight");

std::vector<nlohmann::json> read_runs(const std::string& file) {
    std::vector<nlohmann::json> runs;
    std::ifstream in(file);
    for (std::string line; std::getline(in, line);) runs.push_back(nlohmann::json::parse(line));
    return runs;
}
}  // namespace

TEST_CASE("make bench: every combination's runs, their medians in results.md, a failed front-end named, the plot" *
          doctest::skip(!kHaveKitti)) {
    kuupvo::test::TempDir dir;
    const std::string build =
        fs::absolute(fs::path(kuupvo::test::built_program("kuupvod")).parent_path().parent_path());
    const std::string script = "cd '" + kuupvo::test::source_path("") + "' && KUUPVO_DATA='" +
                               fs::path(kuupvo::test::data_path("kitti-mini-straight")).parent_path().string() +
                               "' SEQUENCES=kitti FRONT_ENDS='orb bogus' SCALES=1 THREADS=1 REPEAT=2 WORK='" +
                               dir.file("work") + "' RESULTS='" + dir.file("results") + "' tools/bench/run-bench.sh '" +
                               build + "'";
    kuupvo::test::ChildProcess bench({"/bin/sh", "-c", script}, dir.file("stdout"), dir.file("stderr"));
    const auto code = bench.wait_exit(900.0);
    REQUIRE(code.has_value());
    const std::string output = read_text(dir.file("stdout")) + read_text(dir.file("stderr"));
    REQUIRE_MESSAGE(*code == 0, output);

    // Two repetitions of two front-ends, the warm-up left out.
    const auto runs = read_runs(dir.file("work/runs.jsonl"));
    REQUIRE(runs.size() == 4);
    std::vector<double> orb_ate;
    for (const auto& run : runs) {
        CHECK(run["sequence"] == "kitti");
        CHECK(run["threads"] == 1);
        if (run["front_end"] == "bogus") {
            CHECK(run["exit_status"] != 0);
            CHECK(run["summary"].is_null());
            continue;
        }
        CHECK(run["exit_status"] == 0);
        CHECK(run["summary"]["frames"] == 51);
        CHECK(run["summary"]["tracking"]["with_pose"].get<int>() >= 50);
        REQUIRE(run["eval"].is_object());
        if (run["front_end"] == "orb") orb_ate.push_back(run["eval"]["ape"]["translation_m"]["rmse"].get<double>());
    }
    REQUIRE(orb_ate.size() == 2);

    const std::string report = read_text(dir.file("results/results.md"));
    CHECK_MESSAGE(report.find(" cores, ") != std::string::npos, report);  // the machine is named
    CHECK(report.find("| orb | 1 | 1 core | ") != std::string::npos);
    // The bogus name fails at start-up, and the report says why instead of leaving the row out.
    CHECK_MESSAGE(report.find("| bogus | 1 | 1 core | no run completed: ") != std::string::npos, report);
    // With two repetitions the median is their mean: the ORB row carries it.
    char ate[32];
    std::snprintf(ate, sizeof ate, "| %.4f |", (orb_ate[0] + orb_ate[1]) / 2);
    const auto orb_row = report.substr(report.find("| orb | 1 | 1 core | "));
    CHECK_MESSAGE(orb_row.substr(0, orb_row.find('\n')).find(ate) != std::string::npos, orb_row);
    // The thesis's figures are quoted beside this machine's.
    CHECK(report.find("| orb | thesis, Jetson Orin Nano | 16.7 | 20.4 | 31.2 | 90.9 |") != std::string::npos);
    CHECK(report.find("| orb | kuupvo, this machine, 1 core, KITTI | ") != std::string::npos);

    const std::string png = read_text(dir.file("results/speed_accuracy.png"));
    REQUIRE(png.size() > 1000);
    CHECK(png.substr(1, 3) == "PNG");
}
