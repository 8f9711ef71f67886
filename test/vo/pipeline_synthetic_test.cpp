// vo::Pipeline on a kuupvo-synth drive rendered in the test: the rover's case of slow motion (1 cm per frame) seen
// through the 160 degree fisheye, with its in-place turns. A small version of the `make accuracy` runs, with the
// bounds this pipeline holds now (the targets, 98 % and 1 % of the path, are not reached yet).
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "test/support/slip_episodes.hpp"
#include "tools/eval/evaluation.hpp"
#include "tools/synth/sequence.hpp"
#include "vo/motion/bearing_geometry.hpp"
#include "vo/pipeline.hpp"
#include "vo/scale/scale_estimator.hpp"

using namespace kuupvo;

namespace {

struct DriveResult {
    Trajectory reference, estimate;
    std::vector<Pose> reference_per_frame;
    std::vector<std::optional<Pose>> estimate_per_frame;  ///< empty where the frame had no pose
    int frames = 0, tracked = 0;
};

/// The in-place turns of a drive: runs of frames whose true rotation exceeds half a degree per frame.
/// For each, the angle between the true and the estimated rotation over the run [deg]; a turn with an unposed
/// end gets 180.
std::vector<double> turn_errors_deg(const DriveResult& drive) {
    std::vector<double> errors;
    const std::size_t n = drive.reference_per_frame.size();
    std::size_t i = 1;
    while (i < n) {
        auto turning = [&](std::size_t k) {
            return (drive.reference_per_frame[k - 1].inverse() * drive.reference_per_frame[k]).rotation_angle() >
                   vo::deg_to_rad(0.5);
        };
        if (!turning(i)) {
            ++i;
            continue;
        }
        const std::size_t start = i - 1;
        while (i < n && turning(i)) ++i;
        const std::size_t end = i - 1;
        const auto& a = drive.estimate_per_frame[start];
        const auto& b = drive.estimate_per_frame[end];
        if (!a || !b) {
            errors.push_back(180.0);
            continue;
        }
        const Pose truth = drive.reference_per_frame[start].inverse() * drive.reference_per_frame[end];
        const Pose estimate = a->inverse() * *b;
        errors.push_back(vo::rad_to_deg((truth.inverse() * estimate).rotation_angle()));
    }
    return errors;
}

/// A 640x360 fisheye square drive of `frames` frames: 5 s of driving per side, then a 90 degree turn on the spot.
synth::SynthParams slow_fisheye_square(int frames) {
    synth::SynthParams params;
    params.frames = frames;
    params.camera.width = 640;
    params.camera.height = 360;
    params.trajectory.side_m = 1.0;
    return params;
}

/// Called for every frame with its index in the sequence and the pipeline's odometry.
using FrameObserver = std::function<void(const synth::Sequence&, int, const vo::Odometry&)>;

DriveResult drive(const synth::SynthParams& params, const vo::PipelineConfig& config,
                  const FrameObserver& observe = {}) {
    auto sequence = synth::Sequence::create(params);
    REQUIRE_MESSAGE(sequence.ok(), sequence.message());
    auto pipeline = vo::Pipeline::create(synth::calibration_of(params.camera), config, monotonic_clock());
    REQUIRE_MESSAGE(pipeline.ok(), pipeline.message());
    DriveResult result;
    for (int i = 0; i < (*sequence)->frames(); ++i) {
        Frame frame;
        frame.image = (*sequence)->render(i);
        frame.sequence = static_cast<std::uint64_t>(i);
        frame.capture_time = Timestamp::from_seconds((*sequence)->time(i));
        result.reference.poses.push_back((*sequence)->camera_pose((*sequence)->time(i)));
        result.reference_per_frame.push_back(result.reference.poses.back());
        result.reference.stamps.push_back(frame.capture_time);
        const vo::Odometry& odometry = (*pipeline)->process(frame);
        if (observe) observe(**sequence, i, odometry);
        ++result.frames;
        result.tracked += odometry.state == vo::TrackingState::tracking;
        result.estimate_per_frame.emplace_back();
        if (odometry.has_pose) {
            result.estimate.poses.push_back(odometry.T_w_c);
            result.estimate.stamps.push_back(odometry.capture_time);
            result.estimate_per_frame.back() = odometry.T_w_c;
        }
    }
    return result;
}

/// A drive's accuracy as the issue measures it: coverage and ATE RMSE after Sim(3) alignment, and its turns.
struct DriveAccuracy {
    double coverage = 0, ate_m = 0, path_m = 0, worst_turn_deg = 0;
    std::size_t turns = 0;
};

DriveAccuracy accuracy_of(const DriveResult& result, const char* name) {
    eval::EvalOptions options;
    options.align = eval::AlignMode::sim3;
    auto report = eval::evaluate(result.reference, result.estimate, options);
    REQUIRE_MESSAGE(report.ok(), report.message());
    DriveAccuracy accuracy;
    accuracy.coverage = report->coverage;
    accuracy.ate_m = report->ape_translation_m.rmse;
    accuracy.path_m = report->ref_path_length_m;
    const std::vector<double> turns = turn_errors_deg(result);
    accuracy.turns = turns.size();
    for (double e : turns) accuracy.worst_turn_deg = std::max(accuracy.worst_turn_deg, e);
    MESSAGE(std::string(name) << ": " << result.tracked << "/" << result.frames << " tracked, coverage "
                              << accuracy.coverage << ", ATE RMSE " << accuracy.ate_m << " m on " << accuracy.path_m
                              << " m, " << accuracy.turns << " turns, worst " << accuracy.worst_turn_deg << " deg");
    return accuracy;
}

}  // namespace

TEST_CASE(
    "pipeline: a slow fisheye square drive with in-place turns: 98 % posed, ATE under 1 % of the path, "
    "every turn within 2 degrees") {
    const synth::SynthParams params = slow_fisheye_square(300);
    const vo::PipelineConfig config;  // the defaults: KLT feature tracks on the fisheye's own bearings
    REQUIRE(config.tracking.mode == vo::TrackingMode::feature_tracks);
    REQUIRE(config.features.type == vo::FrontEndType::klt);
    // Keyframes that the median distance made while the rover turned on the spot. With the rotation taken out of
    // that distance (the default), a turn adds nothing to it: at most one per turn, where the drive before it
    // completes the distance (the raw pixel distance made 11 in the 2 turns).
    int turn_keyframes_by_distance = 0;
    // The first keyframe is the initialisation's, and it names that.
    std::optional<vo::KeyframeRule> first_keyframe_rule;
    const auto count_turn_keyframes = [&](const synth::Sequence& sequence, int i, const vo::Odometry& o) {
        if (o.keyframe && !first_keyframe_rule) first_keyframe_rule = o.keyframe_rule;
        if (i == 0 || !o.keyframe || o.keyframe_rule != vo::KeyframeRule::median_distance) return;
        const Pose step = sequence.camera_pose(sequence.time(i - 1)).inverse() * sequence.camera_pose(sequence.time(i));
        if (step.rotation_angle() > vo::deg_to_rad(0.5)) ++turn_keyframes_by_distance;
    };
    const DriveResult result = drive(params, config, count_turn_keyframes);
    const DriveAccuracy accuracy = accuracy_of(result, "synthetic square");
    REQUIRE(accuracy.path_m > 2.0);  // the drive reached its third side
    REQUIRE(accuracy.turns >= 2);
    CHECK(accuracy.coverage >= 0.98);
    CHECK(accuracy.ate_m <= 0.01 * accuracy.path_m);
    CHECK(accuracy.worst_turn_deg <= 2.0);
    CHECK(turn_keyframes_by_distance <= static_cast<int>(accuracy.turns));
    REQUIRE(first_keyframe_rule);
    CHECK(*first_keyframe_rule == vo::KeyframeRule::initialisation);
}

TEST_CASE(
    "pipeline: fast in-place turns, 9 degrees a frame at 10 Hz, on the fisheye square: 98 % posed, ATE under "
    "1 % of the path, every turn within 2 degrees") {
    // The thesis's worst case: a quick turn on the spot at a low frame rate, where ORB-SLAM2 loses 38 frames.
    synth::SynthParams params = slow_fisheye_square(150);
    params.fps = 10;
    params.trajectory.turn_rate_deg_s = 90;
    const DriveAccuracy accuracy = accuracy_of(drive(params, vo::PipelineConfig{}), "fast turns");
    REQUIRE(accuracy.turns >= 2);
    CHECK(accuracy.coverage >= 0.98);
    CHECK(accuracy.ate_m <= 0.01 * accuracy.path_m);
    CHECK(accuracy.worst_turn_deg <= 2.0);
}

TEST_CASE(
    "pipeline: a drive that starts with a 90 degree tank turn: the orientation from the first frame on, the map "
    "once it drives, and every pose in the first frame's world") {
    // Nothing to initialise from while the rover turns on the spot: each frame's orientation is estimated against
    // the initialisation's reference (state orientation_only, the translation not yet known), and the map
    // starts from the reference's pose once the drive gives parallax, so no later pose jumps by the turn.
    synth::SynthParams params = slow_fisheye_square(200);
    params.trajectory.start_turn_deg = 90;  // 4.5 s at 20 deg/s, then the square's first side
    params.camera.mount_forward_m = 0;      // over the turning centre: the turn itself has no baseline
    std::vector<vo::TrackingState> states;
    const DriveResult result =
        drive(params, vo::PipelineConfig{},
              [&](const synth::Sequence&, int, const vo::Odometry& o) { states.push_back(o.state); });
    const auto is_turning = [&](std::size_t k) {
        return (result.reference_per_frame[k - 1].inverse() * result.reference_per_frame[k]).rotation_angle() >
               vo::deg_to_rad(0.5);
    };
    std::size_t turn_end = 1;
    while (turn_end < states.size() && is_turning(turn_end)) ++turn_end;
    REQUIRE(turn_end >= 80);  // the tank turn's frames
    int oriented_in_turn = 0, tracked_after = 0;
    double worst_deg = 0, sum_sq_deg = 0;
    for (std::size_t k = 0; k < states.size(); ++k) {
        if (k < turn_end) oriented_in_turn += states[k] == vo::TrackingState::orientation_only;
        if (k >= turn_end) tracked_after += states[k] == vo::TrackingState::tracking;
        const auto& estimate = result.estimate_per_frame[k];
        if (!estimate) continue;
        // Orientation relative to the first frame, whose pose is the world's origin in both.
        const Pose truth = result.reference_per_frame[0].inverse() * result.reference_per_frame[k];
        const double error_deg = vo::rad_to_deg((truth.inverse() * *estimate).rotation_angle());
        worst_deg = std::max(worst_deg, error_deg);
        sum_sq_deg += error_deg * error_deg;
    }
    const int posed = static_cast<int>(std::count_if(result.estimate_per_frame.begin(), result.estimate_per_frame.end(),
                                                     [](const std::optional<Pose>& p) { return p.has_value(); }));
    const double rms_deg = std::sqrt(sum_sq_deg / std::max(1, posed));
    MESSAGE("tank turn first: " << oriented_in_turn << " of " << turn_end << " turn frames oriented, " << tracked_after
                                << " of " << states.size() - turn_end << " drive frames tracked, " << posed
                                << " posed, orientation RMS " << rms_deg << " deg, worst " << worst_deg << " deg");
    CHECK(oriented_in_turn >= static_cast<int>(turn_end) - 2);  // all but the first frame and one more
    CHECK(tracked_after >= static_cast<int>(states.size() - turn_end) * 8 / 10);
    CHECK(posed >= static_cast<int>(states.size()) * 95 / 100);
    CHECK(rms_deg <= 2.0);
    CHECK(worst_deg <= 4.0);
}

namespace {
/// The metric trajectory of a ScaleEstimator and the slip episodes it found [s].
struct MetricRun {
    explicit MetricRun(bool wheels) : wheels(wheels) {}
    void add(const synth::Sequence& sequence, int i, const vo::Odometry& odometry) {
        if (wheels) {
            const double distance = sequence.wheel_odometry()[static_cast<std::size_t>(i)];
            estimator.add_wheel(WheelOdometrySample{odometry.capture_time, distance});
        }
        const vo::MetricOdometry& metric = estimator.update(odometry);
        slips.add(odometry.capture_time.seconds(), metric.slip.slipping);
        if (!metric.has_pose) return;
        trajectory.poses.push_back(metric.T_w_c);
        trajectory.stamps.push_back(odometry.capture_time);
    }
    double ate_share_of_path(const Trajectory& reference) const {
        eval::EvalOptions options;
        options.align = eval::AlignMode::se3;  // no scale correction: the trajectory must be in metres itself
        auto report = eval::evaluate(reference, trajectory, options);
        REQUIRE_MESSAGE(report.ok(), report.message());
        return report->ape_translation_m.rmse / report->ref_path_length_m;
    }

    bool wheels;
    vo::ScaleEstimator estimator{vo::ScaleConfig{}};
    Trajectory trajectory;
    test::SlipEpisodeRecorder slips;
};
}  // namespace

TEST_CASE(
    "pipeline + scale: a rendered fisheye square drive in metres, SE(3) only: ATE within 2 % of the path with "
    "wheels (5 % noise, slip episodes) and camera height, 4 % with the camera height alone, slips within 1 s") {
    synth::SynthParams params = slow_fisheye_square(400);
    params.wheel_odometry.slip_sigma = 0.05;
    params.wheel_odometry.slip_episode_share = 0.1;
    MetricRun with_wheels(true), height_only(false);
    std::vector<test::SlipEpisode> true_slips;
    const DriveResult result =
        drive(params, vo::PipelineConfig{}, [&](const synth::Sequence& sequence, int i, const vo::Odometry& odometry) {
            if (i == 0)
                for (const auto& e : sequence.slip_episodes()) true_slips.push_back({e.start_s, e.end_s});
            with_wheels.add(sequence, i, odometry);
            height_only.add(sequence, i, odometry);
        });
    const double wheels_ate = with_wheels.ate_share_of_path(result.reference);
    const double height_ate = height_only.ate_share_of_path(result.reference);
    const vo::MetricOdometry& fused = with_wheels.estimator.last();
    MESSAGE("wheels + height: ATE " << 100 * wheels_ate << " % of the path, " << fused.metres_per_unit << " m/unit ("
                                    << vo::scale_source_name(fused.source) << ", " << fused.wheel_measurements
                                    << " wheel and " << fused.height_measurements
                                    << " height measurements); height only: " << 100 * height_ate << " %; "
                                    << true_slips.size() << " slip episodes, " << with_wheels.slips.episodes().size()
                                    << " detected");
    CHECK(fused.scale_is_metric);
    CHECK(wheels_ate <= 0.02);
    CHECK(height_only.estimator.last().scale_is_metric);
    CHECK(height_only.estimator.last().source == vo::ScaleSource::camera_height);
    CHECK(height_ate <= 0.04);
    CHECK(height_only.slips.episodes().empty());
    REQUIRE(!true_slips.empty());
    test::check_slips_found_within_1s(true_slips, with_wheels.slips.episodes());
}

// The daemon defers a keyframe's bundle adjustment until its pose is out (vo::Pipeline::refine_map). The keyframe
// then gets the pose tracking gave it; every other pose is the one an adjustment at once gives, whether
// refine_map() ran after the keyframe or process() ran it first.
TEST_CASE("pipeline: a deferred bundle adjustment waits for refine_map(), and the poses do not depend on who runs it") {
    for (const auto mode : {vo::TrackingMode::feature_tracks, vo::TrackingMode::keyframe_matching}) {
        vo::PipelineConfig config;
        config.tracking.mode = mode;
        if (mode == vo::TrackingMode::keyframe_matching) config.features.type = vo::FrontEndType::orb;
        CAPTURE(static_cast<int>(mode));
        const synth::SynthParams params = slow_fisheye_square(130);
        auto sequence = synth::Sequence::create(params);
        REQUIRE_MESSAGE(sequence.ok(), sequence.message());
        const CameraCalibration calibration = synth::calibration_of(params.camera);
        auto at_once = vo::Pipeline::create(calibration, config, monotonic_clock());
        auto refined_after = vo::Pipeline::create(calibration, config, monotonic_clock());
        auto refined_first = vo::Pipeline::create(calibration, config, monotonic_clock());
        REQUIRE(at_once.ok());
        REQUIRE(refined_after.ok());
        REQUIRE(refined_first.ok());
        (*refined_after)->defer_map_refinement(true);
        (*refined_first)->defer_map_refinement(true);
        int keyframes = 0, adjustments = 0, posed = 0, differing = 0;
        for (int i = 0; i < (*sequence)->frames(); ++i) {
            Frame frame;
            frame.image = (*sequence)->render(i);
            frame.sequence = static_cast<std::uint64_t>(i);
            frame.capture_time = Timestamp::from_seconds((*sequence)->time(i));
            const vo::Odometry a = (*at_once)->process(frame);
            const vo::Odometry b = (*refined_after)->process(frame);
            const vo::Odometry c = (*refined_first)->process(frame);
            auto adjusted = (*refined_after)->refine_map();
            REQUIRE_MESSAGE(adjusted.ok(), adjusted.message());
            // The initialisation adjusts at once; every later keyframe waits.
            const bool deferred_keyframe = b.keyframe && b.keyframe_rule != vo::KeyframeRule::initialisation;
            CHECK(*adjusted == deferred_keyframe);
            adjustments += *adjusted;
            auto nothing = (*at_once)->refine_map();
            REQUIRE(nothing.ok());
            CHECK(!*nothing);

            CHECK(b.has_pose == c.has_pose);
            CHECK(b.keyframe == c.keyframe);
            CHECK(b.T_w_c.translation() == c.T_w_c.translation());
            CHECK(b.T_w_c.rotation().coeffs() == c.T_w_c.rotation().coeffs());
            CHECK(a.has_pose == b.has_pose);
            CHECK(a.keyframe == b.keyframe);
            const bool same = a.T_w_c.translation() == b.T_w_c.translation() &&
                              a.T_w_c.rotation().coeffs() == b.T_w_c.rotation().coeffs();
            CHECK(same != deferred_keyframe);
            differing += !same;
            posed += b.has_pose;
            keyframes += b.keyframe;
        }
        MESSAGE(keyframes << " keyframes, " << adjustments << " deferred adjustments; " << differing << " of " << posed
                          << " poses differ from those with the adjustment at once");
        CHECK(adjustments >= 2);
    }
}
