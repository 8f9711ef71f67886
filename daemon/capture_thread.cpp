#include "daemon/capture_thread.hpp"

#include <algorithm>

#include "common/log.hpp"

namespace kuupvo::daemon {

namespace {
/// Longest wait without a ring heartbeat, well under the one second in which readers may call a writer dead.
constexpr std::chrono::nanoseconds kHeartbeatInterval = std::chrono::milliseconds(200);
}  // namespace

// --- FrameHandoff -------------------------------------------------------------------------------------------------

void FrameHandoff::publish(const CaptureState& state) {
    {
        const std::lock_guard<std::mutex> lock(mutex_);
        state_ = state;
    }
    changed_.notify_all();
}

bool FrameHandoff::wait_taken(std::uint64_t frames, std::chrono::nanoseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait_for(lock, timeout, [&] { return stop_ || taken_ >= frames; });
    return !stop_ && taken_ >= frames;
}

bool FrameHandoff::sleep_for(std::chrono::nanoseconds duration) {
    std::unique_lock<std::mutex> lock(mutex_);
    return !changed_.wait_for(lock, duration, [&] { return stop_; });
}

void FrameHandoff::taken(std::uint64_t frames) {
    {
        const std::lock_guard<std::mutex> lock(mutex_);
        taken_ = std::max(taken_, frames);
    }
    changed_.notify_all();
}

void FrameHandoff::wait_written(std::uint64_t frames, std::chrono::nanoseconds timeout) {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait_for(lock, timeout, [&] { return stop_ || state_.finished || state_.frames_written > frames; });
}

CaptureState FrameHandoff::state() const {
    const std::lock_guard<std::mutex> lock(mutex_);
    return state_;
}

void FrameHandoff::stop() {
    {
        const std::lock_guard<std::mutex> lock(mutex_);
        stop_ = true;
    }
    changed_.notify_all();
}

bool FrameHandoff::stopped() const {
    const std::lock_guard<std::mutex> lock(mutex_);
    return stop_;
}

// --- CaptureThread ------------------------------------------------------------------------------------------------

CaptureThread::CaptureThread(std::unique_ptr<capture::FrameSource> source, ipc::FrameRingWriter& ring,
                             FrameHandoff& handoff, Pace pace, Clock& clock,
                             std::optional<std::pair<int, int>> image_size)
    : source_(std::move(source)), ring_(ring), handoff_(handoff), pace_(pace), image_size_(image_size), clock_(clock) {
    thread_ = std::thread([this] { run(); });
}

CaptureThread::~CaptureThread() {
    handoff_.stop();
    join();
}

void CaptureThread::join() {
    if (thread_.joinable()) thread_.join();
}

void CaptureThread::run() {
    Frame frame;
    while (!handoff_.stopped()) {
        auto next = source_->next(frame);
        state_.link = source_->link_status();
        if (!next) {
            state_.end = make_error(source_->name() + ": " + next.message());
            break;
        }
        if (*next == capture::NextFrame::end_of_stream) break;
        if (*next == capture::NextFrame::no_frame_yet) {
            ++state_.camera_waits;
            ring_.heartbeat(clock_.now().ns);
            handoff_.publish(state_);
            continue;
        }
        // Frames stopped and came back (a camera replugged): what the map held may no longer match.
        if (*next == capture::NextFrame::frame_after_reconnect) state_.reconnected_at = state_.frames_written;
        if (!deliver(frame)) break;
        handoff_.publish(state_);
    }
    state_.finished = true;
    handoff_.publish(state_);
}

bool CaptureThread::deliver(const Frame& frame) {
    if (image_size_ && (frame.image.cols != image_size_->first || frame.image.rows != image_size_->second)) {
        state_.end = make_error(log::str(source_->name(), ": frame ", frame.sequence, " is ", frame.image.cols, "x",
                                         frame.image.rows, ", the camera calibration ", image_size_->first, "x",
                                         image_size_->second,
                                         ": give the camera block (camera.width, camera.height "
                                         "and the intrinsics) of the images' size"));
        return false;
    }
    if (pace_ == Pace::realtime) {
        const Timestamp due = pacer_.due(frame.capture_time, clock_.now());
        for (Timestamp now = clock_.now(); now < due; now = clock_.now()) {
            ring_.heartbeat(now.ns);
            if (!handoff_.sleep_for(std::min(kHeartbeatInterval, std::chrono::nanoseconds(due.ns - now.ns))))
                return false;
        }
    } else if (pace_ == Pace::fast) {
        while (!handoff_.wait_taken(state_.frames_written, kHeartbeatInterval)) {
            if (handoff_.stopped()) return false;
            ring_.heartbeat(clock_.now().ns);
        }
    }
    // Pace::live: a camera's frame goes into the ring at once; the VO loop takes the newest and counts the rest.
    if (auto written = ring_.write(frame, clock_.now().ns); !written) {
        state_.end = make_error(source_->name() + ": " + written.message());
        return false;
    }
    ++state_.frames_written;
    return true;
}

}  // namespace kuupvo::daemon
