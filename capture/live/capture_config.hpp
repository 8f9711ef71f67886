#pragma once
// Config of the camera source (the "capture" block): which kind of source, and for a live camera the device, its
// mode, its controls and how a missing or lost device is retried.
#include <array>
#include <string>

#include "capture/live/pixel_format.hpp"
#include "common/config/schema.hpp"
#include "common/result.hpp"

namespace kuupvo::capture {

enum class CaptureKind { replay, v4l2, libcamera };

inline constexpr std::array<config::Name<CaptureKind>, 3> kCaptureKindNames{{
    {"replay", CaptureKind::replay},        ///< a dataset (the "replay" block)
    {"v4l2", CaptureKind::v4l2},            ///< a V4L2 capture device, e.g. the IMX219 on a Jetson
    {"libcamera", CaptureKind::libcamera},  ///< a libcamera camera (Raspberry Pi style systems)
}};

/// How long to wait before the next attempt to open a missing or lost camera: doubling from `initial_s` up to
/// `max_s`.
struct RetryBackoffConfig {
    double initial_s = 0.5;  ///< first wait after a failure [s], in [0.01, 60]
    double max_s = 10.0;     ///< cap of the doubling waits [s], in [0.01, 600]
};

template <class V>
void describe(V& v, RetryBackoffConfig& c) {
    v.field("initial_s", c.initial_s, config::Range<double>{0.01, 60.0});
    v.field("max_s", c.max_s, config::Range<double>{0.01, 600.0});
    v.check(c.initial_s <= c.max_s, "max_s", "must not be smaller than initial_s");
}

struct CaptureConfig {
    CaptureKind kind = CaptureKind::v4l2;  ///< kuupvod without --replay runs this camera
    std::string device = "/dev/video0";  ///< v4l2: the device node; libcamera: the camera id, empty for the first
    int width = 1280;                    ///< requested image width [px], in [16, 8192]
    int height = 720;                    ///< requested image height [px], in [16, 8192]
    PixelFormat pixel_format = PixelFormat::rg10;  ///< requested pixel format, converted to grey for the pipeline
    double fps = 20.0;                   ///< requested frame rate [Hz], in [1, 240]
    int exposure_us = 0;                 ///< exposure time [us], in [0, 1000000]; 0 leaves the driver's setting
    double gain = 0.0;                   ///< analogue gain (device units), in [0, 1000]; 0 leaves the driver's
    int buffer_count = 4;                ///< V4L2 mmap buffers requested, in [2, 16]
    int poll_timeout_ms = 200;           ///< longest wait for a frame before next() says no_frame_yet [ms]
    double stall_timeout_s = 2.0;        ///< no frame for this long [s] counts as a lost camera and reopens it
    bool raw_msb_aligned = false;        ///< 16-bit raw samples in the high bits (Jetson Xavier/Orin VI), not low
    RetryBackoffConfig retry;
};

template <class V>
void describe(V& v, CaptureConfig& c) {
    v.choice("kind", c.kind, kCaptureKindNames);
    v.field("device", c.device);
    v.field("width", c.width, config::Range<int>{16, 8192});
    v.field("height", c.height, config::Range<int>{16, 8192});
    v.choice("pixel_format", c.pixel_format, kPixelFormatNames);
    v.field("fps", c.fps, config::Range<double>{1.0, 240.0});
    v.field("exposure_us", c.exposure_us, config::Range<int>{0, 1000000});
    v.field("gain", c.gain, config::Range<double>{0.0, 1000.0});
    v.field("buffer_count", c.buffer_count, config::Range<int>{2, 16});
    v.field("poll_timeout_ms", c.poll_timeout_ms, config::Range<int>{10, 10000});
    v.field("stall_timeout_s", c.stall_timeout_s, config::Range<double>{0.1, 600.0});
    v.field("raw_msb_aligned", c.raw_msb_aligned);
    v.section("retry", c.retry);
}

/// The size the device settled on must be the one asked for: the calibration (the camera block) is of that mode,
/// and the frame ring's slots are sized from it. Another size is an error naming both and what to change.
Status check_delivered_size(const std::string& device, const CaptureConfig& config, int width, int height);

}  // namespace kuupvo::capture
