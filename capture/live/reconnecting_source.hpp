#pragma once
// The part every live camera shares: a session with the open device (V4L2 or libcamera), and around it the
// recovery that keeps the daemon alive when the camera is missing at start, unplugged, or stops delivering.
// A failed open or an error of the open camera closes it and retries with backoff; the first frame after a loss is
// returned as NextFrame::frame_after_reconnect so the pipeline restarts tracking (firewall reset). The link counts
// as streaming only once the open session has delivered a frame.
#include <functional>
#include <memory>
#include <string>

#include "capture/frame_source.hpp"
#include "capture/live/capture_config.hpp"
#include "capture/live/retry_backoff.hpp"
#include "common/clock.hpp"

namespace kuupvo::capture {

/// One open camera, streaming. Closing it (the destructor) releases the device.
class CameraSession {
public:
    virtual ~CameraSession() = default;
    CameraSession() = default;
    CameraSession(const CameraSession&) = delete;
    CameraSession& operator=(const CameraSession&) = delete;

    /// Waits at most `timeout_ms` for an image and fills frame.image (grey) and frame.capture_time
    /// (CLOCK_MONOTONIC). True with a frame, false when the wait ran out. Frames the device dropped and buffers it
    /// flagged bad are added to `counters`. An error means the device is gone or broken; it is then closed.
    virtual Result<bool> wait_frame(int timeout_ms, Frame& frame, FrameSourceCounters& counters) = 0;
};

using SessionOpener = std::function<Result<std::unique_ptr<CameraSession>>()>;

class ReconnectingSource final : public FrameSource {
public:
    /// Does not open the camera yet: the first next() does, so a missing camera at start is retried like a lost one.
    /// `clock` times the retry loop and its sleeps (CLOCK_MONOTONIC by default; tests pass a fake); it must
    /// outlive the source.
    ReconnectingSource(std::string name, const CaptureConfig& config, SessionOpener open,
                       Clock& clock = monotonic_clock());

    Result<NextFrame> next(Frame& frame) override;
    const std::string& name() const override { return name_; }
    std::optional<CameraCalibration> calibration() const override { return std::nullopt; }
    std::optional<std::size_t> frame_count() const override { return std::nullopt; }
    /// capture.fps, the rate asked of the camera.
    std::optional<double> nominal_fps() const override { return requested_fps_; }
    FrameSourceCounters counters() const override { return counters_; }
    CameraLinkStatus link_status() const override { return status_; }

private:
    void lose(const std::string& why, Timestamp now);

    std::string name_;
    int poll_timeout_ms_;
    double stall_timeout_s_;
    double requested_fps_;
    SessionOpener open_;
    Clock& clock_;
    RetryBackoff backoff_;
    std::unique_ptr<CameraSession> session_;
    CameraLinkStatus status_{CameraLink::waiting, "not opened yet"};
    bool streamed_before_ = false;    // a frame came before: the first frame of a later session is a reconnection
    bool session_delivered_ = false;  // the open session has given a frame: the link is streaming
    Timestamp last_frame_time_;       // when the open camera last gave a frame, or was opened
    FrameSourceCounters counters_;
};

}  // namespace kuupvo::capture
