// vo::ScaleEstimator on a simulated VO: the true camera poses of a kuupvo-synth square drive (terrain, tilt and
// in-place turns as rendered), turned into what the feature-track odometry reports (the first camera's frame as
// the world, a unit that drifts by 30 % over the drive, rotation only during the turns, keyframes while driving
// with noisy triangulated ground points and boulders among them), and the sequence's own wheel odometry with 5 %
// noise, a 2 % encoder bias and its slip episodes. Cheap: no image is rendered.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "test/support/slip_episodes.hpp"
#include "tools/eval/evaluation.hpp"
#include "tools/synth/sequence.hpp"
#include "vo/motion/bearing_geometry.hpp"
#include "vo/scale/scale_estimator.hpp"

using namespace kuupvo;

namespace {

struct SimulatedRun {
    Trajectory reference, estimate;
    std::vector<test::SlipEpisode> true_slips, detected_slips;
    vo::MetricOdometry last;
    bool metric_at_end = false;
    double longest_held_s = 0;          ///< the longest the scale went without a new measurement
    double longest_held_driving_s = 0;  ///< the same, counted only at frames while the rover drives straight
    int metric_frames = 0;              ///< frames whose scale was called metric
};

/// What the wheel readings say, against what the wheels measured.
enum class WheelFault {
    none,
    millimetres_as_metres,  ///< every distance 1000 times too large
    doubled,                ///< twice the distance (a wheel radius entered as the diameter)
    sign_interleaved,       ///< every other reading negated: d, -d, d, -d ...
    one_from_the_future,    ///< one extra reading, a quarter into the drive, stamped 31 years ahead
};

synth::SynthParams drive_params(int frames) {
    synth::SynthParams params;
    params.frames = frames;
    params.terrain.size_m = 24;
    params.trajectory.side_m = 2.0;
    params.wheel_odometry.slip_sigma = 0.05;
    params.wheel_odometry.scale_bias = 0.02;
    params.wheel_odometry.slip_episode_share = 0.1;
    return params;
}

/// The run of the estimator over the simulated VO of `params`' drive; `wheels` false: camera height only.
SimulatedRun simulate(const synth::SynthParams& params, bool wheels, WheelFault fault = WheelFault::none,
                      const vo::ScaleConfig& config = {}) {  // defaults: 0.4 m, 15 degrees down, as kuupvo-synth

    auto sequence = synth::Sequence::create(params);
    REQUIRE_MESSAGE(sequence.ok(), sequence.message());
    const synth::Sequence& seq = **sequence;
    const std::vector<double> wheel_m = seq.wheel_odometry();
    vo::ScaleEstimator estimator(config);
    std::mt19937 random(7);
    std::normal_distribution<double> unit(0.0, 1.0);
    std::uniform_real_distribution<double> uniform(0.0, 1.0);

    SimulatedRun run;
    for (const auto& e : seq.slip_episodes()) run.true_slips.push_back({e.start_s, e.end_s});
    const Pose T_0w = seq.camera_pose(0).inverse();
    const double duration = seq.time(seq.frames() - 1);
    Eigen::Vector3d vo_position = Eigen::Vector3d::Zero();
    Pose previous_truth = seq.camera_pose(0);
    Eigen::Vector3d unseen_motion = Eigen::Vector3d::Zero();  // camera motion during a turn, shown after it
    int frames_since_keyframe = 0;
    test::SlipEpisodeRecorder slips;
    for (int k = 0; k < seq.frames(); ++k) {
        const double t = seq.time(k);
        const Timestamp stamp = Timestamp::from_seconds(t);
        if (wheels) {
            const double measured = wheel_m[static_cast<std::size_t>(k)];
            double reported = measured;
            if (fault == WheelFault::millimetres_as_metres) reported = 1000 * measured;
            if (fault == WheelFault::doubled) reported = 2 * measured;
            if (fault == WheelFault::sign_interleaved && k % 2 == 1) reported = -measured;
            estimator.add_wheel(WheelOdometrySample{stamp, reported});
            if (fault == WheelFault::one_from_the_future && k == seq.frames() / 4) {
                const double years_31_s = 31 * 365.25 * 86400;
                estimator.add_wheel(WheelOdometrySample{Timestamp::from_seconds(t + years_31_s), measured});
            }
        }
        const Pose truth = T_0w * seq.camera_pose(t);
        run.reference.poses.push_back(truth);
        run.reference.stamps.push_back(stamp);

        // Metres per VO unit: 0.1 at the start, drifting to 0.13 by the end.
        const double metres_per_unit = 0.1 * (1.0 + 0.3 * t / duration);
        const Pose step = previous_truth.inverse() * truth;
        const bool turning = k > 0 &&
                             wheel_m[static_cast<std::size_t>(k)] == wheel_m[static_cast<std::size_t>(k - 1)] &&
                             step.rotation_angle() > vo::deg_to_rad(0.2);
        const Eigen::Vector3d motion = truth.translation() - previous_truth.translation();
        previous_truth = truth;
        vo::Odometry odometry;
        odometry.capture_time = stamp;
        odometry.sequence = static_cast<std::uint64_t>(k);
        odometry.has_pose = true;
        odometry.state = k == 0 ? vo::TrackingState::initialising : vo::TrackingState::tracking;
        if (turning) {
            unseen_motion += motion;  // a rotation-only estimate keeps the position
            odometry.rotation_only = true;
        } else {
            const Eigen::Vector3d noise(unit(random), unit(random), unit(random));
            vo_position += (motion + unseen_motion) / metres_per_unit + 0.02 * noise * motion.norm() / metres_per_unit;
            unseen_motion.setZero();
        }
        odometry.T_w_c = Pose(truth.rotation(), vo_position);
        ++frames_since_keyframe;
        if (!turning && k > 0 && frames_since_keyframe >= 5) {
            frames_since_keyframe = 0;
            odometry.keyframe = true;
            // Ground ahead of the camera at 0.7 to 4 m, 1 % depth noise; a fifth of the points on boulders.
            const Pose T_c_w = seq.camera_pose(t).inverse();
            const Pose T_w_c = seq.camera_pose(t);
            const Eigen::Vector3d forward = (T_w_c.rotation() * Eigen::Vector3d::UnitZ()).normalized();
            const Eigen::Vector2d ahead = Eigen::Vector2d(forward.x(), forward.y()).normalized();
            const Eigen::Vector2d left(-ahead.y(), ahead.x());
            for (int i = 0; i < 80; ++i) {
                const double along = 0.7 + 3.3 * uniform(random), across = -2.0 + 4.0 * uniform(random);
                const Eigen::Vector2d xy =
                    Eigen::Vector2d(T_w_c.translation().x(), T_w_c.translation().y()) + along * ahead + across * left;
                double z = seq.terrain().height(xy.x(), xy.y());
                if (uniform(random) < 0.2) z += 0.05 + 0.25 * uniform(random);
                Eigen::Vector3d p_c = T_c_w * Eigen::Vector3d(xy.x(), xy.y(), z);
                if (p_c.z() < 0.2) continue;
                p_c *= 1.0 + 0.01 * unit(random);
                odometry.keyframe_points_c.push_back(p_c / metres_per_unit);
            }
        }
        const vo::MetricOdometry& metric = estimator.update(odometry);
        run.longest_held_s = std::max(run.longest_held_s, metric.held_s);
        if (!turning && frames_since_keyframe == 0)
            run.longest_held_driving_s = std::max(run.longest_held_driving_s, metric.held_s);
        if (metric.scale_is_metric) ++run.metric_frames;
        run.estimate.poses.push_back(metric.T_w_c);
        run.estimate.stamps.push_back(stamp);
        slips.add(t, metric.slip.slipping);
    }
    run.detected_slips = slips.episodes();
    run.last = estimator.last();
    return run;
}

double ate_share_of_path(const SimulatedRun& run, double* path = nullptr) {
    eval::EvalOptions options;
    options.align = eval::AlignMode::se3;
    auto report = eval::evaluate(run.reference, run.estimate, options);
    REQUIRE_MESSAGE(report.ok(), report.message());
    if (path) *path = report->ref_path_length_m;
    return report->ape_translation_m.rmse / report->ref_path_length_m;
}

}  // namespace

TEST_CASE(
    "scale estimator: wheels and camera height on a simulated square drive: ATE (SE3) within 2 % of the "
    "path, every slip episode found within 1 s, scale_is_metric") {
    const SimulatedRun run = simulate(drive_params(1200), true);
    double path = 0;
    const double ate = ate_share_of_path(run, &path);
    MESSAGE("wheels + height: ATE " << 100 * ate << " % of " << path << " m; scale " << run.last.metres_per_unit << " ("
                                    << vo::scale_source_name(run.last.source) << ", sigma "
                                    << 100 * run.last.relative_sigma << " %); " << run.true_slips.size()
                                    << " slip episodes, " << run.detected_slips.size() << " detected");
    REQUIRE(path > 6.0);
    CHECK(ate <= 0.02);
    CHECK(run.last.scale_is_metric);
    CHECK(run.last.source == vo::ScaleSource::fused);
    // The drifting unit ends at 0.13 m.
    CHECK(run.last.metres_per_unit == doctest::Approx(0.13).epsilon(0.05));
    REQUIRE(run.true_slips.size() >= 2);
    test::check_slips_found_within_1s(run.true_slips, run.detected_slips);
}

TEST_CASE(
    "scale estimator: wheels and camera height on a simulated figure8 drive: ATE (SE3) within 2 % of the "
    "path, slips within 1 s; the camera height alone within 4 %") {
    synth::SynthParams params = drive_params(1200);
    params.trajectory.type = synth::TrajectoryType::figure8;
    const SimulatedRun fused = simulate(params, true);
    const SimulatedRun height = simulate(params, false);
    const double fused_ate = ate_share_of_path(fused), height_ate = ate_share_of_path(height);
    MESSAGE("figure8: wheels + height ATE " << 100 * fused_ate << " %, height only " << 100 * height_ate << " %; "
                                            << fused.true_slips.size() << " slip episodes, "
                                            << fused.detected_slips.size() << " detected");
    CHECK(fused_ate <= 0.02);
    CHECK(fused.last.scale_is_metric);
    CHECK(height_ate <= 0.04);
    CHECK(height.last.scale_is_metric);
    REQUIRE(!fused.true_slips.empty());
    test::check_slips_found_within_1s(fused.true_slips, fused.detected_slips);
}

/// The ATE (SE3) [m] of a run, and the path's length into `path`.
double ate_m(const SimulatedRun& run, double& path) { return ate_share_of_path(run, &path) * path; }

TEST_CASE(
    "scale estimator: wheels reporting millimetres as metres (1000x) are left out as faster than "
    "vo.scale.wheels.max_speed_mps, and, with the top speed out of the way, by the cross-check with the camera "
    "height: the path is as good as with the camera height alone") {
    const synth::SynthParams params = drive_params(1200);
    double path = 0;
    const double height_alone = ate_m(simulate(params, false), path);
    const SimulatedRun run = simulate(params, true, WheelFault::millimetres_as_metres);
    const double ate = ate_m(run, path);
    vo::ScaleConfig fast;
    fast.wheels.max_speed_mps = 1000;
    const SimulatedRun crosschecked = simulate(params, true, WheelFault::millimetres_as_metres, fast);
    const double crosschecked_ate = ate_m(crosschecked, path);
    MESSAGE("1000x wheels: ATE " << ate << " m (top speed), " << crosschecked_ate << " m (cross-check) on " << path
                                 << " m; the camera height alone " << height_alone << " m; "
                                 << run.last.wheel_readings_rejected << " readings left out; metric at "
                                 << run.metric_frames << " and " << crosschecked.metric_frames << " frames");
    CHECK(ate <= 1.2 * height_alone);
    CHECK(crosschecked_ate <= 1.2 * height_alone);
    CHECK(run.last.source == vo::ScaleSource::camera_height);
    CHECK(crosschecked.last.source == vo::ScaleSource::camera_height);
    // At 0.2 m/s, 200 m/s by the wheels: the readings while driving are left out (in the turns the distance
    // stands still, and ten of them in a row restart the history, to be left out again as the rover drives on).
    CHECK(run.last.wheel_readings_rejected >= 800);
    CHECK(crosschecked.last.wheel_readings_rejected == 0);
    CHECK(crosschecked.last.sources_disagree);
    CHECK(crosschecked.last.scale_disagreements == 1);
    CHECK_FALSE(crosschecked.last.scale_is_metric);
    CHECK(crosschecked.metric_frames == 0);
}

TEST_CASE(
    "scale estimator: wheels reporting twice the distance disagree with the camera height: left out, never "
    "metric, the path as good as with the camera height alone, no slip") {
    const synth::SynthParams params = drive_params(1200);
    double path = 0;
    const double height_alone = ate_m(simulate(params, false), path);
    const SimulatedRun run = simulate(params, true, WheelFault::doubled);
    const double ate = ate_m(run, path);
    MESSAGE("2x wheels: ATE " << ate << " m on " << path << " m; the camera height alone " << height_alone
                              << " m; metric at " << run.metric_frames << " frames; " << run.detected_slips.size()
                              << " slip episodes");
    CHECK(ate <= 1.2 * height_alone);
    CHECK(run.last.source == vo::ScaleSource::camera_height);
    CHECK(run.last.sources_disagree);
    CHECK(run.last.scale_disagreements == 1);
    CHECK(run.metric_frames == 0);
    CHECK(run.detected_slips.empty());
}

TEST_CASE(
    "scale estimator: readings d and -d interleaved: the ones going backwards are left out and counted, the "
    "rest fuse as usual") {
    const SimulatedRun run = simulate(drive_params(1200), true, WheelFault::sign_interleaved);
    double path = 0;
    const double ate = ate_m(run, path);
    MESSAGE("d/-d wheels: ATE " << ate << " m on " << path << " m; " << run.last.wheel_readings_rejected
                                << " readings left out");
    CHECK(ate <= 0.02 * path);
    CHECK(run.last.source == vo::ScaleSource::fused);
    CHECK(run.last.scale_is_metric);
    // Every odd reading of the 1200.
    CHECK(run.last.wheel_readings_rejected == 600);
}

TEST_CASE(
    "scale estimator: one reading stamped 31 years ahead costs vo.scale.wheels.restart_after_readings "
    "readings, not the rest of the drive: the wheels fuse and slips are found after it") {
    const SimulatedRun run = simulate(drive_params(1200), true, WheelFault::one_from_the_future);
    double path = 0;
    const double ate = ate_m(run, path);
    MESSAGE("a reading 31 years ahead: ATE " << ate << " m on " << path << " m; " << run.last.wheel_readings_rejected
                                             << " readings left out; " << run.detected_slips.size() << " of "
                                             << run.true_slips.size() << " slip episodes found");
    CHECK(ate <= 0.02 * path);
    CHECK(run.last.source == vo::ScaleSource::fused);
    CHECK(run.last.scale_is_metric);
    // It is taken (nothing in the estimator knows the time); the nine after it are left out as not newer, and the
    // tenth restarts the history from them.
    CHECK(run.last.wheel_readings_rejected == 9);
    test::check_slips_found_within_1s(run.true_slips, run.detected_slips);
}

TEST_CASE(
    "scale estimator: the camera height alone on a simulated square drive: ATE (SE3) within 4 % of the "
    "path, no slip without wheels") {
    const SimulatedRun run = simulate(drive_params(1200), false);
    const double ate = ate_share_of_path(run);
    MESSAGE("height only: ATE " << 100 * ate << " % of the path; scale " << run.last.metres_per_unit << " (sigma "
                                << 100 * run.last.relative_sigma << " %)");
    CHECK(ate <= 0.04);
    CHECK(run.last.source == vo::ScaleSource::camera_height);
    CHECK(run.last.scale_is_metric);
    CHECK(run.detected_slips.empty());
}

TEST_CASE(
    "scale estimator: the scale is held through the in-place turns, and measured again at every keyframe "
    "once the rover drives on") {
    const SimulatedRun run = simulate(drive_params(1200), false);
    // kuupvo-synth turns 90 degrees at 20 deg/s: 4.5 s without a keyframe.
    MESSAGE("longest held " << run.longest_held_s << " s, " << run.longest_held_driving_s << " s at keyframes");
    CHECK(run.longest_held_s >= 4.0);
    // At keyframes while driving the ground plane measures: the scale is fresh again.
    CHECK(run.longest_held_driving_s <= 0.5);  // a keyframe whose plane fit failed now and then
}

namespace {

/// A tracked frame of a VO that has moved to `vo_position` [VO units], looking along its z axis.
vo::Odometry tracked_at(double t, const Eigen::Vector3d& vo_position) {
    vo::Odometry odometry;
    odometry.capture_time = Timestamp::from_seconds(t);
    odometry.has_pose = true;
    odometry.state = vo::TrackingState::tracking;
    odometry.T_w_c = Pose(Eigen::Matrix3d::Identity(), vo_position);
    return odometry;
}

/// The same frame as a keyframe whose points lie on flat ground under a camera at the default mount (0.4 m up,
/// pitched 15 degrees down) with a VO unit of `metres_per_unit`.
vo::Odometry keyframe_over_ground(double t, const Eigen::Vector3d& vo_position, double metres_per_unit) {
    vo::Odometry odometry = tracked_at(t, vo_position);
    odometry.keyframe = true;
    const double pitch = vo::deg_to_rad(15), height = 0.4 / metres_per_unit;
    for (int i = 0; i < 8; ++i) {
        for (int j = 0; j < 5; ++j) {
            // Ahead by `along` and to the side by `across` on the ground, in the camera frame (x right, y down).
            const double along = (1.0 + 0.4 * i) / metres_per_unit, across = (-1.0 + 0.5 * j) / metres_per_unit;
            odometry.keyframe_points_c.emplace_back(-across, -std::sin(pitch) * along + std::cos(pitch) * height,
                                                    std::cos(pitch) * along + std::sin(pitch) * height);
        }
    }
    return odometry;
}

}  // namespace

TEST_CASE(
    "scale estimator: a pose that has moved before the first scale is withheld, then goes out at that scale "
    "with no jump; the origin goes out at once") {
    vo::ScaleConfig config;
    config.wheels.enabled = false;
    vo::ScaleEstimator estimator(config);
    vo::Odometry origin = tracked_at(0.0, Eigen::Vector3d::Zero());
    origin.state = vo::TrackingState::initialising;
    const vo::MetricOdometry first = estimator.update(origin);
    CHECK(first.has_pose);
    CHECK_FALSE(first.awaiting_scale);

    // The initialisation's keyframe sees no ground: no scale, so its position (in VO units) stays out.
    vo::Odometry no_ground = tracked_at(0.1, {0, 0, 1.0});
    no_ground.keyframe = true;
    const vo::MetricOdometry withheld = estimator.update(no_ground);
    CHECK_FALSE(withheld.has_pose);
    CHECK(withheld.awaiting_scale);
    CHECK(withheld.source == vo::ScaleSource::none);
    CHECK(withheld.T_w_c.translation().norm() == 0.0);

    // The next keyframe measures 0.5 m per VO unit: all the motion so far goes out at it.
    const vo::MetricOdometry scaled = estimator.update(keyframe_over_ground(0.2, {0, 0, 1.5}, 0.5));
    REQUIRE(scaled.has_pose);
    CHECK_FALSE(scaled.awaiting_scale);
    CHECK(scaled.source == vo::ScaleSource::camera_height);
    CHECK(scaled.metres_per_unit == doctest::Approx(0.5).epsilon(1e-6));
    CHECK(scaled.T_w_c.translation().z() == doctest::Approx(0.75).epsilon(1e-6));
    const vo::MetricOdometry next = estimator.update(tracked_at(0.3, {0, 0, 1.7}));
    CHECK(next.T_w_c.translation().z() == doctest::Approx(0.85).epsilon(1e-6));
}

TEST_CASE(
    "scale estimator: with no measurement within vo.scale.first_scale_wait_s, poses go out in VO units, never "
    "metric, and the first scale applies from then on; no slip while they wait") {
    vo::ScaleConfig config;
    config.wheels.enabled = false;  // the wheels' readings only feed the slip detector
    config.first_scale_wait_s = 1.0;
    vo::ScaleEstimator estimator(config);
    estimator.add_wheel(WheelOdometrySample{Timestamp::from_seconds(0.0), 0.0});
    estimator.update(tracked_at(0.0, Eigen::Vector3d::Zero()));
    // 0.1 VO units and 0.05 m by the wheels a frame at 10 Hz; the first withheld frame is at 0.1 s, so the wait
    // ends at 1.1 s. The withheld pose stays at the origin while the wheels turn: that is no slip.
    int withheld = 0, slipping = 0;
    for (int k = 1; k <= 10; ++k) {
        const double t = 0.1 * k;
        estimator.add_wheel(WheelOdometrySample{Timestamp::from_seconds(t), 0.5 * t});
        const vo::MetricOdometry& metric = estimator.update(tracked_at(t, {0, 0, t}));
        if (metric.awaiting_scale) ++withheld;
        if (metric.slip.slipping) ++slipping;
    }
    CHECK(withheld == 10);
    CHECK(slipping == 0);
    const vo::MetricOdometry waited = estimator.update(tracked_at(1.1, {0, 0, 1.1}));
    REQUIRE(waited.has_pose);
    CHECK_FALSE(waited.scale_is_metric);
    CHECK(waited.source == vo::ScaleSource::none);
    CHECK(waited.metres_per_unit == 1.0);
    CHECK(waited.T_w_c.translation().z() == doctest::Approx(1.1));
    const vo::MetricOdometry measured = estimator.update(keyframe_over_ground(1.2, {0, 0, 1.3}, 0.5));
    CHECK(measured.metres_per_unit == doctest::Approx(0.5).epsilon(1e-6));
    CHECK(measured.T_w_c.translation().z() == doctest::Approx(1.1 + 0.5 * 0.2).epsilon(1e-6));
}

TEST_CASE("scale estimator: with vo.scale off, every pose goes out at once in VO units") {
    vo::ScaleConfig config;
    config.enabled = false;
    vo::ScaleEstimator estimator(config);
    estimator.update(tracked_at(0.0, Eigen::Vector3d::Zero()));
    const vo::MetricOdometry moved = estimator.update(tracked_at(0.1, {0, 0, 1.0}));
    CHECK(moved.has_pose);
    CHECK_FALSE(moved.awaiting_scale);
    CHECK(moved.T_w_c.translation().z() == 1.0);
}

TEST_CASE(
    "scale estimator: the fusion window holds the newest vo.scale.fusion.window_keyframes measurements and "
    "any younger than window_s") {
    vo::ScaleConfig config;
    config.wheels.enabled = false;
    config.fusion.window_keyframes = 10;
    config.fusion.window_s = 2.95;
    const auto run = [&](double keyframe_interval_s) {
        // 40 keyframes: the first 20 measure 0.5 m per VO unit, the last 20 0.48 (a step small enough to pass the
        // outlier test, to show which measurements are in the window).
        vo::ScaleEstimator estimator(config);
        estimator.update(tracked_at(0.0, Eigen::Vector3d::Zero()));
        vo::MetricOdometry last;
        for (int k = 1; k <= 40; ++k) {
            const double metres_per_unit = k <= 20 ? 0.5 : 0.48;
            last = estimator.update(keyframe_over_ground(k * keyframe_interval_s, {0, 0, 0.1 * k}, metres_per_unit));
        }
        return last;
    };
    // Keyframes 0.1 s apart (as at KITTI): the last 2.95 s hold the 30 from keyframe 11 on, 10 of them at 0.5. The
    // mean of their camera heights in VO units per metre, inverted: 1 / ((10 / 0.5 + 20 / 0.48) / 30).
    const vo::MetricOdometry dense = run(0.1);
    CHECK(dense.height_measurements == 30);
    CHECK(dense.metres_per_unit == doctest::Approx(30 / (10 / 0.5 + 20 / 0.48)).epsilon(1e-6));
    // Keyframes 1 s apart (as on the rover): 2.95 s hold only 3, so the newest 10 are the window, all at 0.48.
    const vo::MetricOdometry sparse = run(1.0);
    CHECK(sparse.height_measurements == 10);
    CHECK(sparse.metres_per_unit == doctest::Approx(0.48).epsilon(1e-6));
    // window_s 0: keyframes only.
    config.fusion.window_s = 0;
    const vo::MetricOdometry counted = run(0.1);
    CHECK(counted.height_measurements == 10);
    CHECK(counted.metres_per_unit == doctest::Approx(0.48).epsilon(1e-6));
}
