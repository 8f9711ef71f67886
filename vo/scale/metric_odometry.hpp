#pragma once
// The metric scale stage's result for one frame (vo/scale/scale_estimator.hpp), carried in vo::Odometry.
#include <cstdint>
#include <limits>
#include <string_view>

#include "common/pose.hpp"
#include "vo/scale/slip_detector.hpp"

namespace kuupvo::vo {

enum class ScaleSource { none, camera_height, wheels, fused };

std::string_view scale_source_name(ScaleSource source);

struct MetricOdometry {
    bool has_pose = false;        ///< as the VO's odometry, except while awaiting_scale
    bool awaiting_scale = false;  ///< the VO has a pose away from the origin, but the scale has no measurement
                                  ///< yet: withheld, T_w_c is the last pose given
    Pose T_w_c;                   ///< camera -> world, world as the VO's; metres once scale_is_metric
    double metres_per_unit = 1;   ///< the scale applied to the newest motion [m per VO unit]; 1 before any
    double relative_sigma = std::numeric_limits<double>::infinity();  ///< its 1-sigma uncertainty, relative
    bool scale_is_metric = false;  ///< relative_sigma is below vo.scale.fusion.metric_below
    ScaleSource source = ScaleSource::none;
    int height_measurements = 0;    ///< inliers of the camera-height window
    int wheel_measurements = 0;     ///< inliers of the wheel window
    double held_s = 0;              ///< capture time since the newest keyframe that measured the scale [s]: how
                                    ///< long the scale in use has been held (through turns, stops, resets); 0
                                    ///< before any measurement
    bool has_wheel_data = false;    ///< wheel readings have arrived (slip can be judged)
    bool sources_disagree = false;  ///< the wheel scale is farther from the camera height's than their combined
                                    ///< uncertainty allows (vo.scale.fusion.disagreement_sigmas): the wheels are left
                                    ///< out and scale_is_metric is false
    std::uint64_t scale_disagreements = 0;      ///< such episodes so far
    std::uint64_t wheel_readings_rejected = 0;  ///< readings left out so far (vo/scale/wheel_distance.hpp)
    SlipEstimate slip;
};

}  // namespace kuupvo::vo
