#include <doctest/doctest.h>

#include <string>

#include "daemon/loop_status.hpp"

using namespace kuupvo;

namespace {
ipc::StatusReport tracking_report() {
    ipc::StatusReport report;
    report.state = ipc::DaemonState::tracking;
    report.frames_captured = 51;
    report.frames_processed = 20;
    report.frames_dropped = 31;
    report.overruns = 20;
    report.loop_budget_ms = 97.1f;
    report.stage_ms.total = 231.0f;
    report.latency_mean_ms = 262.5f;
    return report;
}
}  // namespace

TEST_CASE("loop status: the scale of the estimator as VO_STATUS carries it, an unknown sigma as 1e30") {
    vo::MetricOdometry metric;
    metric.metres_per_unit = 0.0408;
    metric.relative_sigma = 0.0095;
    metric.scale_is_metric = true;
    metric.source = vo::ScaleSource::fused;
    metric.height_measurements = 10;
    metric.wheel_measurements = 8;
    metric.held_s = 3.25;
    metric.slip.known = true;
    metric.slip.ratio = 0.52;
    metric.slip.slipping = true;
    const ipc::ScaleStatus status = daemon::scale_status(metric);
    CHECK(status.scale_is_metric);
    CHECK(status.metres_per_vo_unit == 0.0408);
    CHECK(status.relative_sigma == doctest::Approx(0.0095));
    CHECK(status.source == ipc::ScaleSource::fused);
    CHECK(status.height_measurements == 10);
    CHECK(status.wheel_measurements == 8);
    CHECK(status.held_s == doctest::Approx(3.25));
    CHECK(status.slip_known);
    CHECK(status.slip_ratio == doctest::Approx(0.52));
    CHECK(status.slipping);

    const ipc::ScaleStatus before_any = daemon::scale_status(vo::MetricOdometry{});
    CHECK(before_any.source == ipc::ScaleSource::none);
    CHECK(before_any.relative_sigma == 1e30f);
    CHECK(before_any.metres_per_vo_unit == 1.0);
    CHECK_FALSE(before_any.scale_is_metric);
}

TEST_CASE("loop status: the STATUS= line mentions the scale once there is one, a held scale and a slip episode") {
    ipc::StatusReport report = tracking_report();
    const std::string counts =
        "tracking: 9.8 fps; 51 captured = 20 processed + 31 dropped; 20 overruns of 97.1 ms; 231.0 ms/frame, "
        "latency 262.5 ms; shedding 0";
    CHECK(daemon::status_line(report, 9.8) == counts);  // no scale yet (or vo.scale off): nothing about it

    report.scale.source = ipc::ScaleSource::camera_height;
    report.scale.metres_per_vo_unit = 0.05;
    CHECK(daemon::status_line(report, 9.8) == counts + "; scale 0.05 m/unit camera height, not metric yet");

    report.scale.source = ipc::ScaleSource::fused;
    report.scale.metres_per_vo_unit = 0.040812;
    report.scale.relative_sigma = 0.0095f;
    report.scale.scale_is_metric = true;
    report.scale.held_s = 0.4f;
    CHECK(daemon::status_line(report, 9.8) == counts + "; scale 0.04081 m/unit +-0.9 % fused, metric");

    report.scale.held_s = 3.25f;
    report.scale.slipping = true;
    report.scale.slip_ratio = 0.52f;
    CHECK(daemon::status_line(report, 9.8) ==
          counts + "; scale 0.04081 m/unit +-0.9 % fused, metric, held 3.2 s; slipping 52 %");
}
