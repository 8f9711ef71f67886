#pragma once
// Preprocessing of each camera image before feature detection: greyscale, then either undistortion into the
// virtual pinhole (vo/camera/undistorter.hpp) or the camera image as it is, downscaled by a configurable factor,
// then optional contrast-limited adaptive histogram equalisation (CLAHE) for dark scenes.
//
//     auto pre = Preprocessor::create(camera, config.preprocess, config.undistort);   // once
//     pre->process(frame.image, image);                                               // per frame
//     // features found in `image` are pixels of pre->output_camera()
#include <optional>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "common/config/schema.hpp"
#include "common/result.hpp"
#include "vo/camera/camera_model.hpp"
#include "vo/camera/undistorter.hpp"

namespace kuupvo::vo {

/// Each key's meaning and range are in describe() below.
struct ClaheConfig {
    bool enabled = false;
    double clip_limit = 2.0;
    int tiles = 8;
};

template <class V>
void describe(V& v, ClaheConfig& c) {
    v.field("enabled", c.enabled,
            config::Doc("contrast-limited adaptive histogram equalisation (CLAHE), for dark scenes"));
    v.field("clip_limit", c.clip_limit, config::Range<double>{0.1, 100.0},
            config::Doc("contrast limit per tile, relative to a flat histogram"));
    v.field("tiles", c.tiles, config::Range<int>{1, 64}, config::Doc("tiles across and down the image"));
}

/// The "vo.preprocess" block; each key's meaning and range are in describe() below.
struct PreprocessConfig {
    bool undistort = false;
    double downscale = 1.0;
    ClaheConfig clahe;
};

template <class V>
void describe(V& v, PreprocessConfig& c) {
    v.field("undistort", c.undistort,
            config::Doc("resample each image into the virtual pinhole of `vo.undistort`; `false` keeps the camera's "
                        "own projection, and the pipeline works on bearings through the camera model. Off by "
                        "default: a 160 degree fisheye resampled into a pinhole stretches its rim, where a rover sees "
                        "most of the ground moving, and tracks there were lost sooner")
                .tuned_on("kuupvo-synth drives"));
    v.field("downscale", c.downscale, config::Range<double>{1.0, 8.0},
            config::Doc("working image size = camera size / downscale (applied within the undistortion)"));
    v.section("clahe", c.clahe);
}

class Preprocessor {
public:
    static Result<Preprocessor> create(const CameraModel& camera, const PreprocessConfig& config,
                                       const UndistortConfig& undistort);

    /// `image`: 8-bit grey or BGR of the camera's size; `out`: 8-bit grey, reallocated only when its size changes.
    Status process(const cv::Mat& image, cv::Mat& out);

    /// The camera whose pixels `out` holds: the (downscaled) virtual pinhole, or the downscaled camera.
    const CameraModel& output_camera() const { return output_camera_; }

private:
    Preprocessor(const CameraModel& camera, const PreprocessConfig& config, std::optional<Undistorter> undistorter,
                 CameraModel output_camera);

    CameraModel camera_;
    PreprocessConfig config_;
    std::optional<Undistorter> undistorter_;
    CameraModel output_camera_;
    cv::Ptr<cv::CLAHE> clahe_;
    cv::Mat grey_, resampled_;  // buffers reused from frame to frame
};

}  // namespace kuupvo::vo
