#pragma once
// The ground under the camera from a keyframe's triangulated points: a robust plane fit (RANSAC, then least squares
// on the inliers) on the points seen below the horizon, whose normal must point near the "up" the camera mount
// gives. The plane's distance from the optical centre is the camera height in VO units, so the known height in
// metres divided by it is the metric scale.
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "vo/scale/scale_config.hpp"

namespace kuupvo::vo {

/// The rover's "up" in the camera frame (x right, y down, z forward) of a camera pitched down by `pitch_down_deg`
/// about its x axis: (0, -cos, -sin).
Eigen::Vector3d camera_up(double pitch_down_deg);

struct GroundPlane {
    Eigen::Vector3d normal_c = Eigen::Vector3d::Zero();  ///< unit normal in the camera frame, pointing up
    double height = 0;                                   ///< distance of the optical centre above the plane [VO units]
    int candidates = 0;                                  ///< points below the horizon
    int inliers = 0;                                     ///< of those, within the inlier distance of the plane
    double rms = 0;                                      ///< RMS distance of the inliers from the plane [VO units]
};

class GroundPlaneFitter {
public:
    /// `pitch_down_deg` sets the expected up (vo.scale.camera_pitch_down_deg).
    GroundPlaneFitter(const CameraHeightScaleConfig& config, double pitch_down_deg);

    /// nullopt when too few points lie below the horizon or no plane of the allowed tilt gathers enough inliers.
    /// `points_c` are in the keyframe's camera frame. Deterministic: the same points give the same plane.
    std::optional<GroundPlane> fit(const std::vector<Eigen::Vector3d>& points_c);

private:
    CameraHeightScaleConfig config_;
    Eigen::Vector3d up_c_;
    std::vector<Eigen::Vector3d> candidates_;  ///< reused between keyframes
};

}  // namespace kuupvo::vo
