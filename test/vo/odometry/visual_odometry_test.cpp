// The pipeline's own decisions (vo/odometry/visual_odometry.hpp), for both associations, on short kuupvo-synth
// renders: the origin and initialisation, error exits, the scale stage, the deferred bundle adjustment, firewall
// resets from outside, and in-place turns. Accuracy over whole drives is test/vo/pipeline_synthetic_test.cpp's.
#include <doctest/doctest.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "tools/synth/sequence.hpp"
#include "vo/motion/bearing_geometry.hpp"
#include "vo/pipeline.hpp"

using namespace kuupvo;

namespace {

/// A 640x360 fisheye square drive: 3 s along a 0.6 m side, then a 90 degree turn on the spot at 40 deg/s.
synth::SynthParams short_square(int frames) {
    synth::SynthParams params;
    params.frames = frames;
    params.camera.width = 640;
    params.camera.height = 360;
    params.trajectory.side_m = 0.6;
    params.trajectory.turn_rate_deg_s = 40;
    return params;
}

/// The first frame of the turn after the first side (3 s at 20 frames a second).
constexpr int kTurnStarts = 60;

/// A clock that moves 1 ms at every reading: each stage measures as many milliseconds as it read the clock.
class TickingClock final : public Clock {
public:
    Timestamp now() override { return Timestamp::from_ns(ns_ += 1'000'000); }
    void sleep_for(double) override {}

private:
    std::int64_t ns_ = 0;
};

struct Drive {
    explicit Drive(const synth::SynthParams& params, const vo::PipelineConfig& config) {
        auto made = synth::Sequence::create(params);
        REQUIRE_MESSAGE(made.ok(), made.message());
        sequence = std::move(*made);
        auto created = vo::Pipeline::create(synth::calibration_of(params.camera), config, clock);
        REQUIRE_MESSAGE(created.ok(), created.message());
        pipeline = std::move(*created);
    }
    Frame frame(int i) const {
        Frame f;
        f.image = sequence->render(i);
        f.sequence = static_cast<std::uint64_t>(i);
        f.capture_time = Timestamp::from_seconds(sequence->time(i));
        return f;
    }
    const vo::Odometry& process(int i) { return pipeline->process(frame(i)); }

    TickingClock clock;
    std::unique_ptr<synth::Sequence> sequence;
    std::unique_ptr<vo::Pipeline> pipeline;
};

vo::PipelineConfig config_for(vo::TrackingMode mode) {
    vo::PipelineConfig config;
    config.tracking.mode = mode;
    if (mode == vo::TrackingMode::keyframe_matching) config.features.type = vo::FrontEndType::orb;
    return config;
}

const vo::TrackingMode kModes[] = {vo::TrackingMode::feature_tracks, vo::TrackingMode::keyframe_matching};

const char* mode_name(vo::TrackingMode mode) {
    return mode == vo::TrackingMode::feature_tracks ? "feature_tracks" : "keyframe_matching";
}

}  // namespace

TEST_CASE(
    "visual odometry: the first frame is the origin; a still camera never initialises, keeps its orientation and "
    "invents no motion") {
    for (const vo::TrackingMode mode : kModes) {
        CAPTURE(mode_name(mode));
        Drive drive(short_square(4), config_for(mode));
        const Frame still = drive.frame(0);
        for (int i = 0; i < 6; ++i) {
            Frame f = still;
            f.sequence = static_cast<std::uint64_t>(i);
            f.capture_time = Timestamp::from_seconds(0.05 * i);
            const vo::Odometry& odometry = drive.pipeline->process(f);
            // After the first frame, the orientation is estimated (no turn) and the translation is not known.
            CHECK(odometry.state == (i == 0 ? vo::TrackingState::initialising : vo::TrackingState::orientation_only));
            CHECK(odometry.has_pose);
            CHECK(odometry.T_w_c.translation().norm() == 0.0);
            CHECK(odometry.T_w_c.rotation_angle() <= vo::deg_to_rad(0.05));
            CHECK_FALSE(odometry.keyframe);
            CHECK(odometry.features > 0);
        }
    }
}

TEST_CASE("visual odometry: a frame it cannot use is an error exit with the reason; the next frame goes on") {
    for (const vo::TrackingMode mode : kModes) {
        CAPTURE(mode_name(mode));
        Drive drive(short_square(40), config_for(mode));
        int i = 0;
        for (; i < 30; ++i) drive.process(i);
        REQUIRE(drive.pipeline->process(drive.frame(i - 1)).has_pose);
        Frame wrong = drive.frame(i);
        wrong.image = cv::Mat(100, 100, CV_8UC1, cv::Scalar(128));
        const vo::Odometry& bad = drive.pipeline->process(wrong);
        CHECK(bad.state != vo::TrackingState::tracking);
        CHECK(drive.pipeline->last_error().find("preprocessing frame " + std::to_string(i)) != std::string::npos);
        CHECK(bad.metric.has_value());  // the scale stage sees every frame, error exits too
        for (++i; i < 40; ++i) {
            const vo::Odometry& next = drive.process(i);
            CHECK(next.state == vo::TrackingState::tracking);
        }
    }
}

TEST_CASE("visual odometry: the scale stage is the pipeline's last stage when vo.scale is on, and only then") {
    vo::PipelineConfig config = config_for(vo::TrackingMode::feature_tracks);
    Drive with_scale(short_square(3), config);
    CHECK(with_scale.pipeline->add_wheel(WheelOdometrySample{Timestamp::from_seconds(0.0), 0.0}));
    const vo::Odometry& metric = with_scale.process(0);
    REQUIRE(metric.metric.has_value());
    CHECK(metric.metric->has_wheel_data);
    CHECK(vo::output_pose(metric).has_pose);

    config.scale.enabled = false;
    Drive without(short_square(3), config);
    CHECK_FALSE(without.pipeline->add_wheel(WheelOdometrySample{Timestamp::from_seconds(0.0), 0.0}));
    const vo::Odometry& plain = without.process(0);
    CHECK_FALSE(plain.metric.has_value());
    const vo::OutputPose out = vo::output_pose(plain);
    CHECK(out.has_pose);
    CHECK_FALSE(out.scale_is_metric);
}

TEST_CASE(
    "visual odometry: a deferred keyframe's adjustment runs once, in refine_map or before the next frame, "
    "and its time counts in the frame's motion stage") {
    for (const vo::TrackingMode mode : kModes) {
        CAPTURE(mode_name(mode));
        Drive drive(short_square(kTurnStarts), config_for(mode));
        drive.pipeline->defer_map_refinement(true);
        CHECK(drive.pipeline->refine_map().ok());
        CHECK_FALSE(*drive.pipeline->refine_map());  // nothing owed before any keyframe
        int keyframes_after_initialisation = 0;
        for (int i = 0; i < kTurnStarts && keyframes_after_initialisation < 2; ++i) {
            const vo::Odometry& odometry = drive.process(i);
            if (!odometry.keyframe || odometry.keyframe_rule == vo::KeyframeRule::initialisation) continue;
            ++keyframes_after_initialisation;
            const double motion_before = odometry.times[vo::Stage::motion];
            const double total_before = odometry.times[vo::Stage::total];
            // Its start and end are the only readings of the clock around the adjustment: 1 ms.
            auto refined = drive.pipeline->refine_map();
            REQUIRE_MESSAGE(refined.ok(), refined.message());
            CHECK(*refined);
            CHECK(odometry.times[vo::Stage::motion] == doctest::Approx(motion_before + 1.0));
            CHECK(odometry.times[vo::Stage::total] == doctest::Approx(total_before + 1.0));
            CHECK_FALSE(*drive.pipeline->refine_map());  // once
        }
        CHECK(keyframes_after_initialisation == 2);
    }
}

TEST_CASE("visual odometry: a reset from outside counts, drops the map and continues from the last good pose") {
    for (const vo::TrackingMode mode : kModes) {
        CAPTURE(mode_name(mode));
        Drive drive(short_square(kTurnStarts), config_for(mode));
        int i = 0;
        Pose last;
        for (; i < 35; ++i) {
            const vo::Odometry& odometry = drive.process(i);
            if (odometry.has_pose) last = odometry.T_w_c;
        }
        REQUIRE(drive.pipeline->process(drive.frame(i - 1)).state == vo::TrackingState::tracking);
        last = drive.pipeline->process(drive.frame(i - 1)).T_w_c;
        drive.pipeline->reset();
        const vo::Odometry& after = drive.process(i++);
        CHECK(after.reset_counter == 1);
        CHECK(after.state == vo::TrackingState::initialising);
        CHECK((after.T_w_c.translation() - last.translation()).norm() == 0.0);
        bool tracked_again = false;
        for (; i < kTurnStarts && !tracked_again; ++i) {
            const vo::Odometry& odometry = drive.process(i);
            tracked_again = odometry.state == vo::TrackingState::tracking;
            CHECK(odometry.reset_counter == 1);
        }
        CHECK(tracked_again);
    }
}

TEST_CASE(
    "visual odometry: feature tracks through an in-place turn: rotation-only poses make no keyframe and no "
    "point, and the position holds") {
    // A pinhole of 70 degrees over the turning centre, turning at 40 deg/s: the map's points leave the view within
    // the turn, and the turn has no baseline to triangulate new ones.
    synth::SynthParams params = short_square(kTurnStarts + 40);
    params.camera.model = CameraModelType::pinhole_radtan;
    params.camera.fov_deg = 70;
    params.camera.mount_forward_m = 0;
    Drive drive(params, config_for(vo::TrackingMode::feature_tracks));
    // A rotation-only pose sits at the newest keyframe's position, so all of them since one keyframe share it.
    std::optional<Eigen::Vector3d> since_keyframe;
    int rotation_only = 0;
    for (int i = 0; i < kTurnStarts + 40; ++i) {
        const vo::Odometry& odometry = drive.process(i);
        if (odometry.keyframe) since_keyframe.reset();
        // Rotation-only poses with a map; before it (the drive's first centimetres) they are orientation_only.
        if (!odometry.rotation_only || odometry.state == vo::TrackingState::orientation_only) continue;
        ++rotation_only;
        CHECK_FALSE(odometry.keyframe);
        CHECK(odometry.state == vo::TrackingState::tracking);
        if (!since_keyframe) since_keyframe = odometry.T_w_c.translation();
        CHECK(odometry.T_w_c.translation() == *since_keyframe);
    }
    MESSAGE(rotation_only << " rotation-only frames in the turn");
    CHECK(rotation_only > 0);
}
