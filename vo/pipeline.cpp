// vo::Pipeline::create: checks the calibration and the config, builds the parts, and makes the one pipeline
// (vo/odometry/visual_odometry.hpp) with the association of vo.tracking.mode.
#include "vo/pipeline.hpp"

#include "vo/features/front_end_factory.hpp"
#include "vo/odometry/visual_odometry.hpp"

namespace kuupvo::vo {

std::string_view state_name(TrackingState state) {
    switch (state) {
        case TrackingState::initialising: return "initialising";
        case TrackingState::tracking: return "tracking";
        case TrackingState::lost: return "lost";
        case TrackingState::orientation_only: return "orientation_only";
    }
    return "unknown";
}

std::string_view stage_name(Stage stage) {
    switch (stage) {
        case Stage::preprocess: return "preprocess";
        case Stage::features: return "features";
        case Stage::matching: return "matching";
        case Stage::motion: return "motion";
        case Stage::total: return "total";
    }
    return "unknown";
}

OutputPose output_pose(const Odometry& odometry) {
    OutputPose out;
    if (!odometry.metric) {
        out.state = odometry.state;
        out.has_pose = odometry.has_pose;
        out.T_w_c = odometry.T_w_c;
        return out;
    }
    const MetricOdometry& metric = *odometry.metric;
    // While the scale awaits its first measurement the position would be in VO units: the pose is withheld, and
    // consumers see the metric odometry still initialising.
    out.state = metric.awaiting_scale ? TrackingState::initialising : odometry.state;
    out.has_pose = metric.awaiting_scale ? false : odometry.has_pose;
    out.T_w_c = metric.T_w_c;
    out.scale_is_metric = metric.scale_is_metric;
    return out;
}

Result<std::unique_ptr<Pipeline>> Pipeline::create(const CameraCalibration& calibration, const PipelineConfig& config,
                                                   Clock& clock) {
    auto camera = CameraModel::create(calibration);
    if (!camera) return make_error("vo pipeline: camera: " + camera.message());
    auto preprocessor = Preprocessor::create(*camera, config.preprocess, config.undistort);
    if (!preprocessor) return make_error("vo pipeline: vo.preprocess: " + preprocessor.message());
    auto front_end = create_front_end(config.features);
    if (!front_end) return make_error("vo pipeline: vo.features: " + front_end.message());
    auto matcher = DescriptorMatcher::create(config.matching);
    if (!matcher) return make_error("vo pipeline: vo.matching: " + matcher.message());
    if (config.tracking.mode == TrackingMode::keyframe_matching && (*front_end)->tracker() != nullptr) {
        return make_error("vo pipeline: vo.features.type \"" + std::string((*front_end)->name()) +
                          "\" is a tracking front-end: it needs vo.tracking.mode \"feature_tracks\" "
                          "(\"keyframe_matching\" matches descriptors)");
    }
    return std::unique_ptr<Pipeline>(std::make_unique<VisualOdometry>(
        config, std::move(*preprocessor), std::move(*front_end), std::move(*matcher), clock));
}

}  // namespace kuupvo::vo
