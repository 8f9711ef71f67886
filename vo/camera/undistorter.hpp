#pragma once
// Undistortion to a virtual pinhole camera: a camera image (pinhole-radtan or fisheye) is resampled into an
// undistorted pinhole image of configurable size and field of view, through remap tables built once. The pipeline
// then works in the virtual pinhole's intrinsics (pinhole()).
#include <array>
#include <optional>
#include <utility>

#include <opencv2/core/mat.hpp>

#include "common/camera_calibration.hpp"
#include "common/config/schema.hpp"
#include "common/result.hpp"
#include "vo/camera/camera_model.hpp"

namespace kuupvo::vo {

/// The "vo.undistort" block; each key's meaning, unit and range are in describe() below.
struct UndistortConfig {
    int width = 0;
    int height = 0;
    double horizontal_fov_deg = 0;
    double focal_px = 0;
};

template <class V>
void describe(V& v, UndistortConfig& c) {
    v.field("width", c.width, config::Range<int>{0, 16384},
            config::Doc("virtual pinhole width; 0 keeps the camera's width").unit("px"));
    v.field("height", c.height, config::Range<int>{0, 16384},
            config::Doc("virtual pinhole height; 0 keeps the camera's height").unit("px"));
    v.field("horizontal_fov_deg", c.horizontal_fov_deg, config::Range<double>{0.0, 170.0},
            config::Doc("horizontal field of view of the virtual pinhole; 0 keeps the camera's own focal lengths")
                .unit("deg"));
    v.field("focal_px", c.focal_px, config::Range<double>{0.0, 1e5},
            config::Doc("focal length of the virtual pinhole; overrides the field of view when not 0").unit("px"));
    v.check(c.horizontal_fov_deg == 0 || c.horizontal_fov_deg >= 1, "horizontal_fov_deg",
            "must be 0 (keep the camera's focal length) or at least 1 degree");
}

class Undistorter {
public:
    /// Builds the remap tables from `camera` into the virtual pinhole that `config` describes, resized by `scale`
    /// (output pixels per pinhole pixel: 0.5 halves its size and focal lengths, for a downscaled pipeline).
    static Result<Undistorter> create(const CameraModel& camera, const UndistortConfig& config, double scale = 1.0);

    /// Resamples an image of the camera's size into the virtual pinhole (bilinear); pixels that see outside the
    /// camera's image or valid field of view are black. `out` is reallocated only when its size or type differ.
    Status apply(const cv::Mat& camera_image, cv::Mat& out) const;

    /// The virtual pinhole: no distortion, principal point at the image centre, square pixels unless it keeps the
    /// camera's own focal lengths.
    const CameraCalibration& pinhole() const { return pinhole_model_.calibration(); }
    const CameraModel& pinhole_model() const { return pinhole_model_; }
    /// The camera the images come from.
    const CameraModel& camera() const { return camera_; }
    /// Whether the tables move every pixel by one and the same offset (a camera without distortion whose principal
    /// point is not the image centre, such as KITTI's rectified images), so that apply() takes its shift path.
    bool resamples_by_shift() const { return shift_.has_value(); }

private:
    /// A table that is one offset for every pixel: the source pixel lies `source_offset` from the output pixel, the
    /// interpolation weights are the same everywhere, and `interior` is the part of the output whose 2x2 source
    /// neighbourhood lies inside the camera image.
    struct UniformShift {
        cv::Point source_offset;
        std::array<int, 4> weights;  ///< cv::remap's fixed-point bilinear weights (sum 2^15): top left, top right,
                                     ///< bottom left, bottom right
        cv::Rect interior;
    };
    static std::optional<UniformShift> find_uniform_shift(const cv::Mat& map_xy, const cv::Mat& map_fraction,
                                                          cv::Size camera_size);
    /// cv::remap of the output pixels in `region` (the whole image, or a part of `out` already allocated).
    void remap(const cv::Mat& camera_image, cv::Mat& out, const cv::Rect& region) const;
    void shift(const UniformShift& shift, const cv::Mat& camera_image, cv::Mat& out) const;

    Undistorter(CameraModel camera, CameraModel pinhole_model, cv::Mat map_xy, cv::Mat map_fraction);

    CameraModel camera_;
    CameraModel pinhole_model_;
    cv::Mat map_xy_;        ///< fixed-point source positions, CV_16SC2 (cv::convertMaps), for a fast cv::remap
    cv::Mat map_fraction_;  ///< their interpolation weights, CV_16UC1
    std::optional<UniformShift> shift_;
};

}  // namespace kuupvo::vo
