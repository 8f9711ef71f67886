#include <doctest/doctest.h>

#include <cmath>
#include <string>

#include "daemon/run_summary.hpp"

using kuupvo::daemon::DurationStats;
using kuupvo::daemon::RunSummary;

TEST_CASE("duration stats: exact mean and deviation, percentiles within half a percent of the nearest rank") {
    DurationStats durations;
    CHECK(durations.stats().count == 0);
    CHECK(durations.stats().median == 0);
    // 1, 2, ..., 1000 ms: mean 500.5, population deviation sqrt((1000^2 - 1) / 12), median (rank 500) 500,
    // p99 (rank 990) 990.
    for (int ms = 1000; ms >= 1; --ms) durations.add(ms);
    const auto s = durations.stats();
    CHECK(s.count == 1000);
    CHECK(s.mean == doctest::Approx(500.5).epsilon(1e-12));
    CHECK(s.stddev == doctest::Approx(std::sqrt((1000.0 * 1000.0 - 1.0) / 12.0)).epsilon(1e-12));
    CHECK(s.median == doctest::Approx(500).epsilon(0.005));
    CHECK(s.p99 == doctest::Approx(990).epsilon(0.005));
}

TEST_CASE("duration stats: one sample, zero and huge durations stay within the samples' range") {
    DurationStats one;
    one.add(12.5);
    CHECK(one.stats().median == 12.5);  // clamped to the only sample, not the bin's centre
    CHECK(one.stats().p99 == 12.5);
    CHECK(one.stats().stddev == 0);

    DurationStats extremes;
    extremes.add(0.0);
    extremes.add(1e9);  // beyond the last bin
    CHECK(extremes.stats().median == 0.0);
    CHECK(extremes.stats().p99 == 1e9);
}

TEST_CASE("run summary: the JSON holds the counts, stage times, latency and process totals") {
    RunSummary summary;
    kuupvo::vo::Odometry odometry;
    odometry.state = kuupvo::vo::TrackingState::tracking;
    odometry.has_pose = true;
    for (int k = 0; k < 4; ++k) {
        odometry.times[kuupvo::vo::Stage::features] = 2.0 * (k + 1);
        odometry.times[kuupvo::vo::Stage::total] = 10.0;
        odometry.keyframe = k != 1;
        odometry.keyframe_rule = k == 0   ? kuupvo::vo::KeyframeRule::median_distance
                                 : k == 1 ? kuupvo::vo::KeyframeRule::none
                                          : kuupvo::vo::KeyframeRule::match_ratio;
        summary.add(odometry);
        summary.add_latency_ms(20.0 + k);
    }
    summary.set_process({2.0, 1.5, 64 << 20});
    const auto j = summary.to_json();
    CHECK(j["frames"] == 4);
    CHECK(j["tracking"]["with_pose"] == 4);
    CHECK(j["tracking"]["keyframes"] == 3);
    CHECK(j["tracking"]["keyframes_by_rule"].size() == 2);
    CHECK(j["tracking"]["keyframes_by_rule"]["median_distance"] == 1);
    CHECK(j["tracking"]["keyframes_by_rule"]["match_ratio"] == 2);
    CHECK(j["stage_ms"]["features"]["mean"].get<double>() == doctest::Approx(5.0));
    CHECK(j["stage_ms"]["features"]["stddev"].get<double>() == doctest::Approx(std::sqrt(5.0)));
    CHECK(j["stage_ms"]["total"]["median"].get<double>() == doctest::Approx(10.0));
    CHECK(j["latency_ms"]["count"] == 4);
    CHECK(j["latency_ms"]["median"].get<double>() == doctest::Approx(21.0).epsilon(0.005));
    CHECK(j["process"]["cpu_percent_of_one_core"].get<double>() == doctest::Approx(75.0));
    CHECK(j["process"]["peak_rss_bytes"] == 64 << 20);

    const std::string report = summary.report();
    CHECK_MESSAGE(report.find("latency           21.") != std::string::npos, report);
    CHECK_MESSAGE(report.find("keyframes         3 (median_distance 1, match_ratio 2)\n") != std::string::npos, report);
    CHECK_MESSAGE(report.find("(75% of one core), peak RSS 64.0 MiB") != std::string::npos, report);
}
