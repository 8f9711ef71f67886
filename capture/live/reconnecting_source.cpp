#include "capture/live/reconnecting_source.hpp"

#include <algorithm>

#include "common/log.hpp"

namespace kuupvo::capture {

ReconnectingSource::ReconnectingSource(std::string name, const CaptureConfig& config, SessionOpener open, Clock& clock)
    : name_(std::move(name)),
      poll_timeout_ms_(config.poll_timeout_ms),
      stall_timeout_s_(config.stall_timeout_s),
      requested_fps_(config.fps),
      open_(std::move(open)),
      clock_(clock),
      backoff_(config.retry) {}

void ReconnectingSource::lose(const std::string& why, Timestamp now) {
    session_.reset();
    status_.link = streamed_before_ ? CameraLink::lost : CameraLink::waiting;
    status_.detail = why;
    backoff_.failed(now);
    log::warn("capture",
              log::str(name_, ": ", why, "; next try in ", seconds_between(backoff_.next_attempt(), now), " s"));
}

Result<NextFrame> ReconnectingSource::next(Frame& frame) {
    Timestamp now = clock_.now();
    if (!session_) {
        if (!backoff_.due(now)) {
            clock_.sleep_for(std::min(seconds_between(backoff_.next_attempt(), now), poll_timeout_ms_ * 1e-3));
            return NextFrame::no_frame_yet;
        }
        auto opened = open_();
        now = clock_.now();
        if (!opened) {
            lose(opened.error().message, now);
            return NextFrame::no_frame_yet;
        }
        session_ = std::move(opened.value());
        session_delivered_ = false;
        last_frame_time_ = now;
        // Still waiting or lost until a frame comes: a device can open and stream nothing (a v4l2loopback node
        // whose writer has gone).
        status_.detail = "opened, waiting for its first frame";
        log::info("capture", name_ + ": opened, waiting for frames");
    }

    auto waited = session_->wait_frame(poll_timeout_ms_, frame, counters_);
    now = clock_.now();
    if (!waited) {
        lose(waited.error().message, now);
        return NextFrame::no_frame_yet;
    }
    if (!*waited) {
        if (seconds_between(now, last_frame_time_) > stall_timeout_s_) {
            lose(log::str("no frame for ", stall_timeout_s_, " s"), now);
        }
        return NextFrame::no_frame_yet;
    }
    last_frame_time_ = now;
    frame.sequence = counters_.frames_delivered + counters_.frames_dropped + counters_.images_skipped;
    frame.source = name_;
    ++counters_.frames_delivered;
    if (session_delivered_) return NextFrame::frame;
    session_delivered_ = true;
    status_ = CameraLinkStatus{};
    backoff_.succeeded();
    const bool reconnected = streamed_before_;
    streamed_before_ = true;
    if (!reconnected) {
        log::info("capture", name_ + ": streaming");
        return NextFrame::frame;
    }
    ++counters_.reconnects;
    log::info("capture", name_ + ": streaming again after a loss");
    return NextFrame::frame_after_reconnect;
}

}  // namespace kuupvo::capture
