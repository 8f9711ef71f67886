#pragma once
// A camera's calibration as plain data: what a config file's camera block or a dataset's calibration file says.
// vo/camera/ turns it into a camera model; capture/ sources that know their calibration return it as this.
#include <array>
#include <string>
#include <vector>

#include "common/config/schema.hpp"

namespace kuupvo {

enum class CameraModelType {
    pinhole_radtan,  ///< pinhole with radial-tangential distortion, OpenCV's order k1 k2 p1 p2 [k3]
    kannala_brandt,  ///< Kannala-Brandt equidistant fisheye, cv::fisheye's k1 k2 k3 k4
};

inline constexpr std::array<config::Name<CameraModelType>, 2> kCameraModelNames{{
    {"pinhole_radtan", CameraModelType::pinhole_radtan},
    {"kannala_brandt", CameraModelType::kannala_brandt},
}};

/// A camera's intrinsics; each key's meaning, unit and range are in describe() below.
struct CameraCalibration {
    CameraModelType model = CameraModelType::pinhole_radtan;
    int width = 1280;
    int height = 720;
    double fx = 640, fy = 640;
    double cx = 639.5, cy = 359.5;
    std::vector<double> distortion;  // empty: none
    bool calibrated = true;

    /// Number of distortion coefficients the model accepts (radtan: 0, 4 or 5; fisheye: 0 or 4).
    bool distortion_size_ok() const {
        const auto n = distortion.size();
        return model == CameraModelType::pinhole_radtan ? (n == 0 || n == 4 || n == 5) : (n == 0 || n == 4);
    }
};

template <class V>
void describe(V& v, CameraCalibration& c) {
    v.choice("model", c.model, kCameraModelNames,
             config::Doc("lens model: pinhole with OpenCV's radial-tangential distortion, or the Kannala-Brandt "
                         "equidistant fisheye of cv::fisheye"));
    v.field("width", c.width, config::Range<int>{1, 16384},
            config::Doc("image width the intrinsics refer to").unit("px"));
    v.field("height", c.height, config::Range<int>{1, 16384},
            config::Doc("image height the intrinsics refer to").unit("px"));
    v.field("fx", c.fx, config::Range<double>{1e-3, 1e6}, config::Doc("focal length along x").unit("px"));
    v.field("fy", c.fy, config::Range<double>{1e-3, 1e6}, config::Doc("focal length along y").unit("px"));
    v.field("cx", c.cx, config::Range<double>{-1e5, 1e5},
            config::Doc("principal point x (pixel centres at integer coordinates)").unit("px"));
    v.field("cy", c.cy, config::Range<double>{-1e5, 1e5}, config::Doc("principal point y").unit("px"));
    v.field("distortion", c.distortion,
            config::Doc("the model's coefficients: `pinhole_radtan` none, `k1 k2 p1 p2` or `k1 k2 p1 p2 k3` "
                        "(OpenCV's order); `kannala_brandt` none or `k1 k2 k3 k4` (cv::fisheye's)"));
    v.check(c.distortion_size_ok(), "distortion",
            c.model == CameraModelType::pinhole_radtan
                ? "pinhole_radtan takes 0, 4 (k1 k2 p1 p2) or 5 (k1 k2 p1 p2 k3) coefficients"
                : "kannala_brandt takes 0 or 4 coefficients (k1 k2 k3 k4)");
    v.field("calibrated", c.calibrated,
            config::Doc("`false` marks placeholder intrinsics that await a calibration (`kuupvo-calibrate`)"));
}

}  // namespace kuupvo
