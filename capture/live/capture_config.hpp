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
/// `max_s`. Each key's meaning, unit and range are in describe() below.
struct RetryBackoffConfig {
    double initial_s = 0.5;
    double max_s = 10.0;
};

template <class V>
void describe(V& v, RetryBackoffConfig& c) {
    v.field("initial_s", c.initial_s, config::Range<double>{0.01, 60.0},
            config::Doc("first wait before reopening a missing camera").unit("s"));
    v.field("max_s", c.max_s, config::Range<double>{0.01, 600.0}, config::Doc("cap of the doubling waits").unit("s"));
    v.check(c.initial_s <= c.max_s, "max_s", "must not be smaller than initial_s");
}

/// The "capture" block; each key's meaning, unit and range are in describe() below.
struct CaptureConfig {
    CaptureKind kind = CaptureKind::v4l2;
    std::string device = "/dev/video0";
    int width = 1280;
    int height = 720;
    PixelFormat pixel_format = PixelFormat::rg10;
    double fps = 20.0;
    int exposure_us = 0;
    double gain = 0.0;
    int buffer_count = 4;
    int poll_timeout_ms = 200;
    double stall_timeout_s = 2.0;
    bool raw_msb_aligned = false;
    RetryBackoffConfig retry;
};

template <class V>
void describe(V& v, CaptureConfig& c) {
    v.choice("kind", c.kind, kCaptureKindNames,
             config::Doc("which camera kuupvod runs without `--replay`; `replay` has none (kuupvod then needs "
                         "`--replay PATH`)"));
    v.field("device", c.device,
            config::Doc("V4L2: the device node; libcamera: the camera id (empty or a `/dev/` path: the first camera)"));
    v.field("width", c.width, config::Range<int>{16, 8192},
            config::Doc("requested width (the driver may adjust it, with a warning)").unit("px"));
    v.field("height", c.height, config::Range<int>{16, 8192}, config::Doc("requested height").unit("px"));
    v.choice("pixel_format", c.pixel_format, kPixelFormatNames,
             config::Doc("requested V4L2 pixel format; every one is converted to 8-bit grey for the pipeline"));
    v.field("fps", c.fps, config::Range<double>{1.0, 240.0},
            config::Doc("requested frame rate (V4L2 timeperframe, libcamera FrameDurationLimits)").unit("Hz"));
    v.field("exposure_us", c.exposure_us, config::Range<int>{0, 1000000},
            config::Doc("exposure time; 0 leaves the driver's").unit("us"));
    v.field("gain", c.gain, config::Range<double>{0.0, 1000.0},
            config::Doc("analogue gain; 0 leaves the driver's").unit("device units"));
    v.field("buffer_count", c.buffer_count, config::Range<int>{2, 16}, config::Doc("mmap (or libcamera) buffers"));
    v.field("poll_timeout_ms", c.poll_timeout_ms, config::Range<int>{10, 10000},
            config::Doc("longest wait for a frame before the source reports none yet").unit("ms"));
    v.field("stall_timeout_s", c.stall_timeout_s, config::Range<double>{0.1, 600.0},
            config::Doc("no frame for this long counts as camera lost; the device is reopened").unit("s"));
    v.field("raw_msb_aligned", c.raw_msb_aligned,
            config::Doc("16-bit raw samples sit in bits 15..6 (the Jetson Xavier and Orin VI) rather than "
                        "low-aligned"));
    v.section("retry", c.retry);
}

/// The size the device settled on must be the one asked for: the calibration (the camera block) is of that mode,
/// and the frame ring's slots are sized from it. Another size is an error naming both and what to change.
Status check_delivered_size(const std::string& device, const CaptureConfig& config, int width, int height);

}  // namespace kuupvo::capture
