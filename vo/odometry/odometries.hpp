#pragma once
// The two odometries behind vo::Pipeline (vo.tracking.mode), made by Pipeline::create from checked parts:
//   keyframe_matching  each frame's descriptors matched against the reference keyframe's: for large motion
//                      between frames (KITTI's 1 m at 10 Hz); describing front-ends only.
//   feature_tracks     features followed from frame to frame (vo/tracking/feature_tracks.hpp), triangulated once
//                      their baseline suffices: for a slow rover; any front-end, KLT included.
#include <memory>

#include "vo/features/features.hpp"
#include "vo/matching/descriptor_matcher.hpp"
#include "vo/pipeline.hpp"
#include "vo/preprocess/preprocessor.hpp"

namespace kuupvo::vo {

std::unique_ptr<Pipeline> make_keyframe_matching_odometry(const PipelineConfig& config, Preprocessor preprocessor,
                                                          std::unique_ptr<FeatureFrontEnd> front_end,
                                                          DescriptorMatcher matcher, StageClock clock);

std::unique_ptr<Pipeline> make_feature_track_odometry(const PipelineConfig& config, Preprocessor preprocessor,
                                                      std::unique_ptr<FeatureFrontEnd> front_end,
                                                      DescriptorMatcher matcher, StageClock clock);

}  // namespace kuupvo::vo
