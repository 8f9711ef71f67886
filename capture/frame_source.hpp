#pragma once
// FrameSource: where frames come from, one interface for every variant (DESIGN.md, capture/). Dataset replay
// sources (capture/replay/) read files; live sources (V4L2, libcamera) own a device. The capture thread owns one
// source and calls next() in a loop; nothing in here knows about the VO pipeline.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include "common/camera_calibration.hpp"
#include "common/frame.hpp"
#include "common/pose.hpp"
#include "common/result.hpp"

namespace kuupvo::capture {

/// What a successful next() produced. Fatal problems (a file vanished) are the Result's error; a live source never
/// fails for a lost device, it reports the loss in link_status() and retries.
enum class NextFrame {
    frame,                  ///< `frame` holds a new image
    end_of_stream,          ///< a finite source is exhausted; every later call says the same
    no_frame_yet,           ///< a live source waited its timeout (or is reconnecting) without an image; call again
    frame_after_reconnect,  ///< `frame` holds the first image since the camera came back: restart tracking from it
};

/// Whether a live source has its camera. Replay sources are always `streaming`.
enum class CameraLink {
    streaming,  ///< the device is open and delivering
    waiting,    ///< never opened yet: the device is missing or refused, retrying with backoff
    lost,       ///< was streaming, then failed (unplugged, ENODEV, EIO): retrying with backoff
};

/// A live source's state for sd_notify STATUS and the LCM status message.
struct CameraLinkStatus {
    CameraLink link = CameraLink::streaming;
    std::string detail;  ///< why the camera is not streaming (the last error), empty while streaming
};

/// Running counts of a source, for status reports.
struct FrameSourceCounters {
    std::uint64_t frames_delivered = 0;  ///< frames handed out by next()
    std::uint64_t images_skipped = 0;    ///< images or buffers that could not be read or decoded and were left out
    std::uint64_t frames_dropped = 0;    ///< live: frames the driver or the drain to the newest buffer never delivered
    std::uint64_t reconnects = 0;        ///< live: times the camera came back after being lost
};

class FrameSource {
public:
    virtual ~FrameSource() = default;
    FrameSource() = default;
    FrameSource(const FrameSource&) = delete;
    FrameSource& operator=(const FrameSource&) = delete;

    /// Fills `frame` with the next image. A live source waits at most its poll timeout for one (no_frame_yet, so
    /// the capture thread can stop cleanly) and recovers from a lost device itself; a replay source reads it from
    /// disk. Images that cannot be read are skipped (counted, with a rate-limited warning) and never returned;
    /// Frame::sequence still counts them, so a gap in it shows where they were.
    virtual Result<NextFrame> next(Frame& frame) = 0;

    /// Names the source in logs and in Frame::source, e.g. "kitti:/data/00".
    virtual const std::string& name() const = 0;

    /// The calibration the source knows (a dataset's calibration file); nullopt when the config must supply it.
    virtual std::optional<CameraCalibration> calibration() const = 0;

    /// T_b_c: maps camera coordinates into the body frame (p_b = T_b_c * p_c), where the source knows it (EuRoC's
    /// T_BS). Ground truth given for the body is turned into camera poses with T_w_c = T_w_b * T_b_c.
    virtual std::optional<Pose> T_b_c() const { return std::nullopt; }

    /// Number of frames (images listed, including any that will turn out unreadable); nullopt for a live camera or
    /// a video whose container does not say.
    virtual std::optional<std::size_t> frame_count() const = 0;

    /// The rate frames are meant to come at [Hz]: a dataset's from its timestamps, a video's from its container, a
    /// camera's as requested. The daemon's frame budget follows it (loop.budget_ms 0). nullopt when unknown (a
    /// dataset of one frame).
    virtual std::optional<double> nominal_fps() const = 0;

    virtual FrameSourceCounters counters() const = 0;

    /// A live source's camera state; the replay sources have no device and are always streaming.
    virtual CameraLinkStatus link_status() const { return {}; }
};

}  // namespace kuupvo::capture
