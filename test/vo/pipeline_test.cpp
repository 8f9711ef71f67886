// vo::Pipeline end to end on the real datasets of ../shared/data (skipped, visibly, when absent): accuracy on
// kitti-mini-straight against its ground truth (kuupvo-eval, Sim(3) alignment), and no invented motion on the static
// camera of euroc-v101-micro.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <vector>

#include "capture/replay/open_replay.hpp"
#include "common/trajectory/trajectory_io.hpp"
#include "daemon/kuupvod_config.hpp"
#include "test/support/data.hpp"
#include "tools/eval/evaluation.hpp"
#include "vo/pipeline.hpp"
#include "vo/scale/scale_estimator.hpp"

using namespace kuupvo;

namespace {

struct Run {
    Trajectory estimate;                 ///< frames with a pose
    std::vector<vo::Odometry> odometry;  ///< every frame
    std::size_t frames = 0;
};

/// The vo block of config/kitti.json, the shipped configuration for KITTI: keyframe matching, as KITTI moves
/// ~1.2 m per frame, with its triangulation and guided-matching windows.
vo::PipelineConfig kitti_config() {
    auto config = daemon::load_config(test::source_path("config/kitti.json"));
    REQUIRE_MESSAGE(config.ok(), config.message());
    REQUIRE(config->vo.tracking.mode == vo::TrackingMode::keyframe_matching);
    return config->vo;
}

/// Every frame of a dataset through a pipeline made with the dataset's calibration, or `camera` for a dataset that
/// has none (TUM RGB-D).
Run run_dataset(const std::string& path, const vo::PipelineConfig& config,
                const std::optional<CameraCalibration>& camera = std::nullopt) {
    Run run;
    auto source = capture::open_replay(path, capture::ReplayConfig{});
    REQUIRE_MESSAGE(source.ok(), source.message());
    const auto calibration = (*source)->calibration() ? (*source)->calibration() : camera;
    REQUIRE(calibration.has_value());
    auto pipeline = vo::Pipeline::create(*calibration, config, monotonic_clock());
    REQUIRE_MESSAGE(pipeline.ok(), pipeline.message());
    for (;;) {
        Frame frame;
        auto next = (*source)->next(frame);
        REQUIRE_MESSAGE(next.ok(), next.message());
        if (*next == capture::NextFrame::end_of_stream) break;
        const vo::Odometry& odometry = (*pipeline)->process(frame);
        ++run.frames;
        run.odometry.push_back(odometry);
        if (odometry.has_pose) {
            run.estimate.poses.push_back(odometry.T_w_c);
            run.estimate.stamps.push_back(odometry.capture_time);
        }
    }
    return run;
}

/// kitti-mini-straight through the shipped KITTI configuration, run once for the tests that look at it.
const Run& kitti_straight_run() {
    static const Run run = run_dataset(test::data_path("kitti-mini-straight"), kitti_config());
    return run;
}

}  // namespace

TEST_CASE("pipeline: kitti-mini-straight has a pose for 50 of 51 frames with an ATE RMSE (Sim3) of at most 0.10 m" *
          doctest::skip(!test::has_data("kitti-mini-straight"))) {
    const std::string path = test::data_path("kitti-mini-straight");
    const Run& run = kitti_straight_run();
    REQUIRE(run.frames == 51);
    CHECK(run.estimate.size() >= 50);

    auto reference = read_tum(path + "/groundtruth.tum");
    REQUIRE_MESSAGE(reference.ok(), reference.message());
    eval::EvalOptions options;
    options.align = eval::AlignMode::sim3;
    auto report = eval::evaluate(*reference, run.estimate, options);
    REQUIRE_MESSAGE(report.ok(), report.message());
    MESSAGE("kitti-mini-straight: " << run.estimate.size() << " poses, ATE RMSE " << report->ape_translation_m.rmse
                                    << " m, max " << report->ape_translation_m.max << " m");
    CHECK(report->pairs >= 50);
    CHECK(report->ape_translation_m.rmse <= 0.10);
    CHECK(run.odometry.back().reset_counter == 0);
    int keyframes = 0;
    std::vector<double> preprocess, features, matching, motion, total;
    for (const auto& odometry : run.odometry) {
        keyframes += odometry.keyframe;
        preprocess.push_back(odometry.times[vo::Stage::preprocess]);
        features.push_back(odometry.times[vo::Stage::features]);
        matching.push_back(odometry.times[vo::Stage::matching]);
        motion.push_back(odometry.times[vo::Stage::motion]);
        total.push_back(odometry.times[vo::Stage::total]);
    }
    // Informational only (timings are never asserted): median ms per stage.
    auto median = [](std::vector<double> v) {
        std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
        return v[v.size() / 2];
    };
    MESSAGE("median ms: preprocess " << median(preprocess) << ", features " << median(features) << ", matching "
                                     << median(matching) << ", motion " << median(motion) << ", total " << median(total)
                                     << "; keyframes " << keyframes);
    CHECK(keyframes >= 2);
}

// KITTI's road is seen only 2 to 10 degrees below the level camera, 9 m away and more, so few and noisy ground points
// make each keyframe's plane: config/kitti.json takes them from 3 degrees below the horizon on. The result on these
// 51 frames depends on that choice (from -1 % to +15 % over nearby settings): a bound on this clip, not a
// calibration of the method. Whether the fused uncertainty falls below vo.scale.fusion.metric_below here is not
// asserted: ORB's keyframes on this clip follow round-off (a bundle adjustment with the same cost to six digits
// gave 7 planes and 3 % once, 10 planes and 11 % the other time), and the synthetic drives test the flag.
TEST_CASE("pipeline: kitti-mini-straight in metres from the camera height alone (1.65 m): scale error at most 5 %" *
          doctest::skip(!test::has_data("kitti-mini-straight"))) {
    const std::string path = test::data_path("kitti-mini-straight");
    const Run& run = kitti_straight_run();
    auto config = daemon::load_config(test::source_path("config/kitti.json"));
    REQUIRE_MESSAGE(config.ok(), config.message());
    REQUIRE(config->vo.scale.camera_height_m == 1.65);
    vo::ScaleEstimator scale(config->vo.scale);
    Trajectory metric;
    for (const vo::Odometry& odometry : run.odometry) {
        const vo::MetricOdometry& m = scale.update(odometry);
        if (!m.has_pose) continue;
        metric.poses.push_back(m.T_w_c);
        metric.stamps.push_back(odometry.capture_time);
    }
    auto reference = read_tum(path + "/groundtruth.tum");
    REQUIRE_MESSAGE(reference.ok(), reference.message());
    eval::EvalOptions options;
    options.align = eval::AlignMode::sim3;  // its scale: how far the metric trajectory is from metres
    auto sim3 = eval::evaluate(*reference, metric, options);
    REQUIRE_MESSAGE(sim3.ok(), sim3.message());
    options.align = eval::AlignMode::se3;
    auto se3 = eval::evaluate(*reference, metric, options);
    REQUIRE_MESSAGE(se3.ok(), se3.message());
    const double scale_error = 1.0 / sim3->alignment.scale - 1.0;
    MESSAGE("kitti-mini-straight, camera height: "
            << scale.last().height_measurements << " ground planes, " << scale.last().metres_per_unit
            << " m per unit (relative sigma " << scale.last().relative_sigma << "), scale error " << 100 * scale_error
            << " %, ATE (SE3) " << se3->ape_translation_m.rmse << " m on " << se3->ref_path_length_m << " m");
    CHECK(scale.last().height_measurements >= 5);
    CHECK(std::abs(scale_error) <= 0.05);
}

namespace {
/// config/kitti.json as a user runs it with another front-end: vo.features.type, and feature tracks for KLT (which
/// cannot match descriptors against a keyframe).
vo::PipelineConfig kitti_config_with(vo::FrontEndType front_end) {
    vo::PipelineConfig config = kitti_config();
    config.features.type = front_end;
    if (front_end == vo::FrontEndType::klt) config.tracking.mode = vo::TrackingMode::feature_tracks;
    return config;
}

struct ClipAccuracy {
    std::size_t posed = 0, metric_posed = 0;
    std::uint32_t resets = 0;
    double vo_ate_sim3_m = 0, metric_ate_se3_m = 0, metric_scale = 0, path_m = 0;
};

/// The VO's own trajectory against the truth after Sim(3), and the metric one (the camera height's scale, as the
/// pipeline's last stage) after SE(3) only.
ClipAccuracy clip_accuracy(const std::string& name, const Run& run) {
    auto reference = read_tum(test::data_path(name) + "/groundtruth.tum");
    REQUIRE_MESSAGE(reference.ok(), reference.message());
    Trajectory metric;
    for (const vo::Odometry& odometry : run.odometry) {
        const vo::OutputPose out = vo::output_pose(odometry);
        if (!out.has_pose) continue;
        metric.poses.push_back(out.T_w_c);
        metric.stamps.push_back(odometry.capture_time);
    }
    eval::EvalOptions options;
    options.align = eval::AlignMode::sim3;
    auto own = eval::evaluate(*reference, run.estimate, options);
    REQUIRE_MESSAGE(own.ok(), own.message());
    auto metric_scale = eval::evaluate(*reference, metric, options);
    REQUIRE_MESSAGE(metric_scale.ok(), metric_scale.message());
    options.align = eval::AlignMode::se3;
    auto metric_se3 = eval::evaluate(*reference, metric, options);
    REQUIRE_MESSAGE(metric_se3.ok(), metric_se3.message());
    ClipAccuracy a;
    a.posed = run.estimate.size();
    a.metric_posed = metric.size();
    a.resets = run.odometry.back().reset_counter;
    a.vo_ate_sim3_m = own->ape_translation_m.rmse;
    a.metric_ate_se3_m = metric_se3->ape_translation_m.rmse;
    a.metric_scale = metric_scale->alignment.scale;
    a.path_m = own->ref_path_length_m;
    MESSAGE(name << ": " << a.posed << " of " << run.frames << " posed, " << a.resets << " resets, ATE (Sim3) "
                 << a.vo_ate_sim3_m << " m; metric: " << a.metric_posed << " posed, ATE (SE3) " << a.metric_ate_se3_m
                 << " m on " << a.path_m << " m, Sim3 scale " << a.metric_scale);
    return a;
}
}  // namespace

// kitti-07-160: two turns of about 90 degrees in 90.6 m of real driving. The bounds are what the pipeline holds
// today, below the targets it is meant to reach (KLT: 155 of 160 posed, ATE 0.25 m; ORB: 155 of 160, 0.50 m; the
// metric trajectory within 1 % and 1.5 % of the path), so that a change that loses ground shows.
TEST_CASE(
    "pipeline: kitti-07-160 with KLT (config/kitti.json): 150 of 160 posed, no reset, ATE (Sim3) at most "
    "0.6 m; metric from the camera height within 1 % of the path (SE3), its scale within 3 %" *
    doctest::skip(!test::has_data("kitti-07-160"))) {
    const Run run = run_dataset(test::data_path("kitti-07-160"), kitti_config_with(vo::FrontEndType::klt));
    REQUIRE(run.frames == 160);
    const ClipAccuracy a = clip_accuracy("kitti-07-160", run);
    CHECK(a.posed >= 150);
    CHECK(a.resets == 0);
    CHECK(a.vo_ate_sim3_m <= 0.6);
    CHECK(a.metric_ate_se3_m <= 0.01 * a.path_m);
    CHECK(std::abs(a.metric_scale - 1.0) <= 0.03);
}

TEST_CASE(
    "pipeline: kitti-07-160 with ORB (config/kitti.json, keyframe matching): at least 45 of 160 posed, at "
    "most one reset" *
    doctest::skip(!test::has_data("kitti-07-160"))) {
    // Far from the target (155 posed, 0.50 m): the matches to the first frame thin out in the first turn before
    // any parallax suffices, and the map it then starts from is lost a few frames on.
    const Run run = run_dataset(test::data_path("kitti-07-160"), kitti_config());
    REQUIRE(run.frames == 160);
    const ClipAccuracy a = clip_accuracy("kitti-07-160", run);
    CHECK(a.posed >= 45);
    CHECK(a.resets <= 1);
}

namespace {
/// tum-fr1-rpy-pitch's orientation against the truth, each pose relative to the first (evo's --align_origin).
struct OrientationAccuracy {
    std::size_t posed = 0;
    double rms_deg = 0, worst_deg = 0;
};
OrientationAccuracy tum_rpy_orientation(vo::FrontEndType front_end) {
    auto config = daemon::load_config(test::source_path("config/tum-freiburg1.json"));
    REQUIRE_MESSAGE(config.ok(), config.message());
    config->vo.features.type = front_end;
    const std::string path = test::data_path("tum-fr1-rpy-pitch");
    const Run run = run_dataset(path, config->vo, config->camera);
    REQUIRE(run.frames == 240);
    auto reference = read_tum(path + "/groundtruth.txt");
    REQUIRE_MESSAGE(reference.ok(), reference.message());
    eval::EvalOptions options;
    options.align = eval::AlignMode::origin;
    auto report = eval::evaluate(*reference, run.estimate, options);
    REQUIRE_MESSAGE(report.ok(), report.message());
    OrientationAccuracy a{run.estimate.size(), report->ape_rotation_deg.rmse, report->ape_rotation_deg.max};
    MESSAGE("tum-fr1-rpy-pitch, " << config::name_of(front_end, vo::kFrontEndNames) << ": " << a.posed
                                  << " of 240 posed, orientation " << a.rms_deg << " deg RMS, " << a.worst_deg
                                  << " deg at worst");
    return a;
}
}  // namespace

// A handheld camera turning in place: the orientation is tracked before the map exists (and after it, from a map of
// a few centimetres of baseline). Bounds as the pipeline holds them today; the targets (95 % posed, 2 degrees RMS,
// 4 at worst) are not reached yet.
TEST_CASE(
    "pipeline: tum-fr1-rpy-pitch, a turn in place: KLT poses 215 of 240 frames, orientation within 8 degrees "
    "RMS of the truth" *
    doctest::skip(!test::has_data("tum-fr1-rpy-pitch"))) {
    const OrientationAccuracy a = tum_rpy_orientation(vo::FrontEndType::klt);
    CHECK(a.posed >= 215);
    CHECK(a.rms_deg <= 8.0);
}

TEST_CASE(
    "pipeline: tum-fr1-rpy-pitch, a turn in place: ORB poses 220 of 240 frames, orientation within 4 degrees "
    "RMS of the truth" *
    doctest::skip(!test::has_data("tum-fr1-rpy-pitch"))) {
    const OrientationAccuracy a = tum_rpy_orientation(vo::FrontEndType::orb);
    CHECK(a.posed >= 220);
    CHECK(a.rms_deg <= 4.0);
}

TEST_CASE(
    "pipeline: the static camera of euroc-v101-micro never initialises, keeps its orientation and invents no "
    "motion" *
    doctest::skip(!test::has_data("euroc-v101-micro"))) {
    const Run run = run_dataset(test::data_path("euroc-v101-micro"), vo::PipelineConfig{});
    REQUIRE(run.frames == 95);
    double worst_deg = 0;
    for (const auto& odometry : run.odometry) {
        // The first frame is the world's origin, by definition; every later one is oriented against it, with the
        // translation not known.
        CHECK(odometry.state == (odometry.sequence == run.odometry.front().sequence
                                     ? vo::TrackingState::initialising
                                     : vo::TrackingState::orientation_only));
        CHECK_FALSE(odometry.keyframe);
        CHECK(odometry.T_w_c.translation().norm() == 0.0);
        worst_deg = std::max(worst_deg, odometry.T_w_c.rotation_angle() * 180.0 / M_PI);
    }
    MESSAGE("euroc-v101-micro: worst orientation " << worst_deg << " deg from the first frame");
    CHECK(worst_deg <= 0.3);
    CHECK(run.estimate.size() == run.frames);
}

TEST_CASE("pipeline: a firewall reset continues from the last good pose and counts" *
          doctest::skip(!test::has_data("kitti-mini-straight"))) {
    auto source = capture::open_replay(test::data_path("kitti-mini-straight"), capture::ReplayConfig{});
    REQUIRE_MESSAGE(source.ok(), source.message());
    auto pipeline = vo::Pipeline::create(*(*source)->calibration(), kitti_config(), monotonic_clock());
    REQUIRE_MESSAGE(pipeline.ok(), pipeline.message());
    constexpr int kResetAfter = 12, kFrames = 24;
    Pose before_reset;
    std::vector<vo::Odometry> after;
    for (int i = 0; i < kFrames; ++i) {
        Frame frame;
        auto next = (*source)->next(frame);
        REQUIRE(next.ok());
        REQUIRE(*next == capture::NextFrame::frame);
        const vo::Odometry& odometry = (*pipeline)->process(frame);
        if (i < kResetAfter) {
            CHECK(odometry.reset_counter == 0);
            if (i == kResetAfter - 1) {
                REQUIRE(odometry.state == vo::TrackingState::tracking);
                before_reset = odometry.T_w_c;
                (*pipeline)->reset();
            }
        } else {
            after.push_back(odometry);
        }
    }
    // Every frame after the reset counts it and starts from the pose before it, never from the origin.
    const double distance_before = before_reset.translation().norm();
    REQUIRE(distance_before > 3.0);
    for (const auto& odometry : after) {
        CHECK(odometry.reset_counter == 1);
        CHECK(odometry.T_w_c.translation().norm() >= distance_before - 1e-9);
    }
    // It initialises again and goes on forward (+z) from there, at about the speed it had.
    REQUIRE(after.back().state == vo::TrackingState::tracking);
    const double frames_on = static_cast<double>(after.back().sequence - (kResetAfter - 1));
    const double speed = distance_before / (kResetAfter - 1);
    const double moved = after.back().T_w_c.translation().z() - before_reset.translation().z();
    CHECK(moved == doctest::Approx(speed * frames_on).epsilon(0.3));
}

TEST_CASE("pipeline: a configuration it cannot run is an error at creation that says why") {
    CameraCalibration calibration;
    vo::PipelineConfig config;
    config.features.type = vo::FrontEndType::klt;
    config.tracking.mode = vo::TrackingMode::keyframe_matching;
    auto klt = vo::Pipeline::create(calibration, config, monotonic_clock());
    REQUIRE_FALSE(klt.ok());
    CHECK(klt.message().find("klt") != std::string::npos);
    CHECK(klt.message().find("feature_tracks") != std::string::npos);
    config.tracking.mode = vo::TrackingMode::feature_tracks;
    CHECK(vo::Pipeline::create(calibration, config, monotonic_clock()).ok());

    calibration.fx = -1;
    auto bad_camera = vo::Pipeline::create(calibration, vo::PipelineConfig{}, monotonic_clock());
    REQUIRE_FALSE(bad_camera.ok());
    CHECK(bad_camera.message().find("camera") != std::string::npos);
}

TEST_CASE("pipeline: load shedding keeps from all of max_features down to half of it" *
          doctest::skip(!test::has_data("kitti-mini-straight"))) {
    auto source = capture::open_replay(test::data_path("kitti-mini-straight"), capture::ReplayConfig{});
    REQUIRE_MESSAGE(source.ok(), source.message());
    vo::PipelineConfig config;
    config.features.type = vo::FrontEndType::orb;  // detects afresh in every frame, so the counts are exact
    config.features.max_features = 1000;
    auto pipeline = vo::Pipeline::create(*(*source)->calibration(), config, monotonic_clock());
    REQUIRE_MESSAGE(pipeline.ok(), pipeline.message());
    Frame frame;
    REQUIRE(*(*source)->next(frame) == capture::NextFrame::frame);
    const int full = (*pipeline)->process(frame).features;
    CHECK(full > 600);  // the grid caps each cell, so textureless cells leave some of the budget unused
    CHECK(full <= 1000);
    (*pipeline)->set_load_level(3, 3);
    CHECK((*pipeline)->process(frame).features <= 500);
    (*pipeline)->set_load_level(0, 3);
    CHECK((*pipeline)->process(frame).features == full);

    // KLT keeps its oldest tracks (they carry the map points) and ends the youngest.
    config.features.type = vo::FrontEndType::klt;
    auto klt = vo::Pipeline::create(*(*source)->calibration(), config, monotonic_clock());
    REQUIRE_MESSAGE(klt.ok(), klt.message());
    CHECK((*klt)->process(frame).features > 600);
    (*klt)->set_load_level(3, 3);
    CHECK((*klt)->process(frame).features <= 500);
}
