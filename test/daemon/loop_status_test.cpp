#include <doctest/doctest.h>

#include <string>

#include "daemon/loop_status.hpp"

using namespace kuupvo;

namespace {
kuupvo::status_t tracking_status() {
    kuupvo::status_t status{};
    status.state = kuupvo::status_t::STATE_TRACKING;
    status.frames_captured = 51;
    status.frames_processed = 20;
    status.frames_dropped = 31;
    status.overruns = 20;
    status.loop_budget_ms = 97.1f;
    status.total_ms = 231.0f;
    status.latency_mean_ms = 262.5f;
    daemon::set_scale_fields(std::nullopt, status);
    return status;
}
}  // namespace

TEST_CASE("loop status: the STATUS= line mentions the scale once there is one, a held scale and a slip episode") {
    kuupvo::status_t status = tracking_status();
    const std::string counts =
        "tracking: 9.8 fps; 51 captured = 20 processed + 31 dropped; 20 overruns of 97.1 ms; 231.0 ms/frame, "
        "latency 262.5 ms; shedding 0";
    CHECK(daemon::status_line(status, 9.8) == counts);  // no scale yet (or vo.scale off): nothing about it

    status.scale_source = kuupvo::status_t::SCALE_SOURCE_CAMERA_HEIGHT;
    status.metres_per_vo_unit = 0.05;
    CHECK(daemon::status_line(status, 9.8) == counts + "; scale 0.05 m/unit camera height, not metric yet");

    status.scale_source = kuupvo::status_t::SCALE_SOURCE_FUSED;
    status.metres_per_vo_unit = 0.040812;
    status.scale_relative_sigma = 0.0095f;
    status.scale_is_metric = true;
    status.scale_held_s = 0.4f;
    CHECK(daemon::status_line(status, 9.8) == counts + "; scale 0.04081 m/unit +-0.9 % fused, metric");

    status.scale_held_s = 3.25f;
    status.slipping = true;
    status.slip_ratio = 0.52f;
    CHECK(daemon::status_line(status, 9.8) ==
          counts + "; scale 0.04081 m/unit +-0.9 % fused, metric, held 3.2 s; slipping 52 %");

    status.scale_source = kuupvo::status_t::SCALE_SOURCE_CAMERA_HEIGHT;
    status.scale_relative_sigma = 0.03f;
    status.scale_is_metric = false;
    status.scale_held_s = 0;
    status.slipping = false;
    status.scale_sources_disagree = true;
    CHECK(daemon::status_line(status, 9.8) ==
          counts + "; scale 0.04081 m/unit +-3.0 % camera height, not metric, wheels disagree with the camera height");
}

TEST_CASE("loop status: the daemon's state is the camera's when it is away, else the last frame's") {
    CHECK(daemon::daemon_state(std::nullopt, capture::CameraLink::streaming) == daemon::DaemonState::starting);
    CHECK(daemon::daemon_state(vo::TrackingState::tracking, capture::CameraLink::streaming) ==
          daemon::DaemonState::tracking);
    CHECK(daemon::daemon_state(vo::TrackingState::lost, capture::CameraLink::streaming) == daemon::DaemonState::lost);
    CHECK(daemon::daemon_state(vo::TrackingState::tracking, capture::CameraLink::lost) ==
          daemon::DaemonState::camera_lost);
}

TEST_CASE("loop status: a period's stage means, latency and frame rate, and a fresh period after restart") {
    daemon::StatusPeriod period(Timestamp::from_seconds(10.0));
    vo::StageTimes times;
    times[vo::Stage::features] = 4.0;
    times[vo::Stage::total] = 10.0;
    period.add(times);
    times[vo::Stage::features] = 6.0;
    times[vo::Stage::total] = 20.0;
    period.add(times);
    period.add_latency_ms(30.0);
    period.add_latency_ms(50.0);
    const vo::StageTimes mean = period.mean_stage_ms();
    CHECK(mean[vo::Stage::features] == doctest::Approx(5.0));
    CHECK(mean[vo::Stage::total] == doctest::Approx(15.0));
    CHECK(mean[vo::Stage::preprocess] == 0.0);
    CHECK(period.mean_latency_ms() == doctest::Approx(40.0));
    CHECK(period.max_latency_ms() == doctest::Approx(50.0));
    CHECK(period.fps(Timestamp::from_seconds(11.0)) == doctest::Approx(2.0));
    period.restart(Timestamp::from_seconds(11.0));
    CHECK(period.frames() == 0);
    CHECK(period.mean_stage_ms()[vo::Stage::total] == 0.0);
    CHECK(period.fps(Timestamp::from_seconds(12.0)) == 0.0);
}
