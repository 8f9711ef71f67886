// vo::Pipeline on a kuupvo-synth drive rendered in the test: the rover's case of slow motion (1 cm per frame) seen
// through the 160 degree fisheye, with its in-place turns. A small version of the `make accuracy` runs, with the
// bounds this pipeline holds now (the targets, 98 % and 1 % of the path, are not reached yet).
#include <doctest/doctest.h>

#include <chrono>

#include "tools/eval/evaluation.hpp"
#include "tools/synth/sequence.hpp"
#include "vo/pipeline.hpp"

using namespace kuupvo;

namespace {

std::int64_t steady_ns() {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
}

struct DriveResult {
    Trajectory reference, estimate;
    int frames = 0, tracked = 0;
};

DriveResult drive(const synth::SynthParams& params, const vo::PipelineConfig& config) {
    auto sequence = synth::Sequence::create(params);
    REQUIRE_MESSAGE(sequence.ok(), sequence.message());
    auto pipeline = vo::Pipeline::create(synth::calibration_of(params.camera), config, steady_ns);
    REQUIRE_MESSAGE(pipeline.ok(), pipeline.message());
    DriveResult result;
    for (int i = 0; i < (*sequence)->frames(); ++i) {
        Frame frame;
        frame.image = (*sequence)->render(i);
        frame.sequence = static_cast<std::uint64_t>(i);
        frame.capture_time = Timestamp::from_seconds((*sequence)->time(i));
        result.reference.poses.push_back((*sequence)->camera_pose((*sequence)->time(i)));
        result.reference.stamps.push_back(frame.capture_time);
        const vo::Odometry& odometry = (*pipeline)->process(frame);
        ++result.frames;
        result.tracked += odometry.state == vo::TrackingState::tracking;
        if (odometry.has_pose) {
            result.estimate.poses.push_back(odometry.T_w_c);
            result.estimate.stamps.push_back(odometry.capture_time);
        }
    }
    return result;
}

}  // namespace

TEST_CASE("pipeline: a slow fisheye square drive with in-place turns is tracked by KLT feature tracks") {
    synth::SynthParams params;
    params.frames = 300;
    params.camera.width = 320;
    params.camera.height = 180;
    params.trajectory.side_m = 1.0;  // 5 s of driving per side, then a 90 degree turn on the spot
    vo::PipelineConfig config;
    config.features.type = vo::FrontEndType::klt;
    REQUIRE(config.tracking.mode == vo::TrackingMode::feature_tracks);
    const DriveResult result = drive(params, config);

    eval::EvalOptions options;
    options.align = eval::AlignMode::sim3;
    auto report = eval::evaluate(result.reference, result.estimate, options);
    REQUIRE_MESSAGE(report.ok(), report.message());
    const double path = report->ref_path_length_m;
    MESSAGE("synthetic square: " << result.tracked << "/" << result.frames << " tracked, coverage "
                                 << report->coverage << ", ATE RMSE " << report->ape_translation_m.rmse << " m on "
                                 << path << " m");
    REQUIRE(path > 2.0);  // the drive reached its second side
    CHECK(result.tracked >= 0.8 * result.frames);
    CHECK(report->coverage >= 0.8);
    CHECK(report->ape_translation_m.rmse <= 0.03 * path);
}
