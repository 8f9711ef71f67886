#include "test/support/test_cameras.hpp"

#include <doctest/doctest.h>

namespace kuupvo::test {

vo::CameraModel kitti_camera() {
    CameraCalibration c;
    c.width = 1226;
    c.height = 370;
    c.fx = c.fy = 707.0912;
    c.cx = 601.8873;
    c.cy = 183.1104;
    auto model = vo::CameraModel::create(c);
    REQUIRE_MESSAGE(model.ok(), model.message());
    return *model;
}

CameraCalibration imx219_like_fisheye() {
    CameraCalibration c;
    c.model = CameraModelType::kannala_brandt;
    c.width = 1280;
    c.height = 720;
    c.fx = 460;
    c.fy = 461;
    c.cx = 641.5;
    c.cy = 358.25;
    c.distortion = {0.02, -0.005, 0.001, -0.0001};
    return c;
}

vo::CameraModel fisheye_camera() {
    auto model = vo::CameraModel::create(imx219_like_fisheye());
    REQUIRE_MESSAGE(model.ok(), model.message());
    return *model;
}

}  // namespace kuupvo::test
