// vo::Pipeline::create: checks the calibration and the config, builds the parts, and picks the odometry of
// vo.tracking.mode (vo/odometry/odometries.hpp).
#include "vo/pipeline.hpp"

#include "vo/features/front_end_factory.hpp"
#include "vo/odometry/odometries.hpp"

namespace kuupvo::vo {

std::string_view state_name(TrackingState state) {
    switch (state) {
        case TrackingState::initialising: return "initialising";
        case TrackingState::tracking: return "tracking";
        case TrackingState::lost: return "lost";
    }
    return "unknown";
}

Result<std::unique_ptr<Pipeline>> Pipeline::create(const CameraCalibration& calibration, const PipelineConfig& config,
                                                   StageClock clock) {
    if (!clock) return make_error("vo pipeline: no stage clock given");
    auto camera = CameraModel::create(calibration);
    if (!camera) return make_error("vo pipeline: camera: " + camera.message());
    auto preprocessor = Preprocessor::create(*camera, config.preprocess, config.undistort);
    if (!preprocessor) return make_error("vo pipeline: vo.preprocess: " + preprocessor.message());
    auto front_end = create_front_end(config.features);
    if (!front_end) return make_error("vo pipeline: vo.features: " + front_end.message());
    auto matcher = DescriptorMatcher::create(config.matching);
    if (!matcher) return make_error("vo pipeline: vo.matching: " + matcher.message());
    if (config.tracking.mode == TrackingMode::feature_tracks)
        return make_feature_track_odometry(config, std::move(*preprocessor), std::move(*front_end),
                                           std::move(*matcher), std::move(clock));
    if ((*front_end)->tracker() != nullptr) {
        return make_error("vo pipeline: vo.features.type \"" + std::string((*front_end)->name()) +
                          "\" is a tracking front-end: it needs vo.tracking.mode \"feature_tracks\" "
                          "(\"keyframe_matching\" matches descriptors)");
    }
    return make_keyframe_matching_odometry(config, std::move(*preprocessor), std::move(*front_end),
                                           std::move(*matcher), std::move(clock));
}

}  // namespace kuupvo::vo
