#pragma once
// Camera models the vo tests share: KITTI's rectified pinhole and a 1280x720 Kannala-Brandt fisheye like the
// rover's IMX219-160.
#include "vo/camera/camera_model.hpp"

namespace kuupvo::test {

/// KITTI odometry sequence 00's left camera (1226x370, no distortion).
vo::CameraModel kitti_camera();
/// A 1280x720 equidistant fisheye with small Kannala-Brandt terms, about 160 degrees across: its calibration and
/// its model.
CameraCalibration imx219_like_fisheye();
vo::CameraModel fisheye_camera();

}  // namespace kuupvo::test
