#pragma once
// The ray of every pixel of a camera, worked out once per camera: both renderers trace rays through the lens
// model's own unprojection, so whatever they draw projects back onto the pixel it was drawn at.
#include <vector>

#include <Eigen/Core>

#include "vo/camera/camera_model.hpp"

namespace kuupvo::synth {

/// The unit ray of each pixel centre in the camera frame, row-major; NaN where the pixel is outside the lens
/// model's valid field of view.
std::vector<Eigen::Vector3f> pixel_bearings(const vo::CameraModel& camera);

}  // namespace kuupvo::synth
