#pragma once
// The capture side of kuupvod (DESIGN.md: data flow): a thread that owns the FrameSource and writes every frame it
// delivers into the shared-memory frame ring, and the small in-process handoff through which it wakes the VO loop.
// The frames themselves travel only through the ring, which other processes read as well.
//
// Pace: `realtime` writes each replayed frame when it is due (ReplayPacer), so the VO loop drops what it has no
// time for; `fast` writes the next frame only once the VO loop has taken the previous one, so none is dropped;
// `live` writes each camera frame as it arrives.
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <utility>

#include "capture/frame_source.hpp"
#include "common/clock.hpp"
#include "common/result.hpp"
#include "common/timestamp.hpp"
#include "daemon/command_line.hpp"
#include "daemon/replay_pacer.hpp"
#include "ipc/frame_ring/frame_ring.hpp"

namespace kuupvo::daemon {

/// What the capture thread knows besides the frames: its camera link, where it stands, how it ended.
struct CaptureState {
    std::uint64_t frames_written = 0;  ///< frames written into the ring so far
    /// Answers of the source without a frame (a live camera missing, reconnecting or between frames): the thread
    /// is alive while the camera is away, which keeps the systemd watchdog fed.
    std::uint64_t camera_waits = 0;
    capture::CameraLinkStatus link;  ///< the source's camera link (replay: always streaming)
    /// Ring index of the first frame after the camera came back; the VO loop resets tracking when it reaches it.
    std::optional<std::uint64_t> reconnected_at;
    bool finished = false;  ///< the source ended, failed, or the thread was stopped
    Status end;             ///< a source or ring error that ended it; ok otherwise
};

/// Wake-ups between the capture thread and the VO loop. Every wait also ends on stop() and after its timeout, so
/// both sides keep a sign of life (ring heartbeat, signal polling) while nothing happens.
class FrameHandoff {
public:
    // The capture thread's side.
    void publish(const CaptureState& state);
    /// Until the VO loop has taken `frames` frames, stop(), or the timeout; true when they were taken.
    bool wait_taken(std::uint64_t frames, std::chrono::nanoseconds timeout);
    /// Sleeps for `duration`, returning early on stop(); true when it slept the whole time.
    bool sleep_for(std::chrono::nanoseconds duration);

    // The VO loop's side.
    /// The loop has taken frames up to ring index frames - 1.
    void taken(std::uint64_t frames);
    /// Until more than `frames` frames were written, the capture thread finished, stop(), or the timeout.
    void wait_written(std::uint64_t frames, std::chrono::nanoseconds timeout);
    CaptureState state() const;

    void stop();
    bool stopped() const;

private:
    mutable std::mutex mutex_;
    std::condition_variable changed_;
    CaptureState state_;
    std::uint64_t taken_ = 0;
    bool stop_ = false;
};

class CaptureThread {
public:
    /// Starts the thread at once; `ring`, `handoff` and `clock` must outlive it. A frame of another size than
    /// `image_size` (width, height: the calibration's, where the source's images must match it) ends the run with
    /// an error naming both.
    CaptureThread(std::unique_ptr<capture::FrameSource> source, ipc::FrameRingWriter& ring, FrameHandoff& handoff,
                  Pace pace, Clock& clock, std::optional<std::pair<int, int>> image_size = std::nullopt);
    /// Stops (handoff.stop()) and joins.
    ~CaptureThread();
    CaptureThread(const CaptureThread&) = delete;
    CaptureThread& operator=(const CaptureThread&) = delete;

    /// Waits for the thread to end (the handoff must have been stopped, or the source must end).
    void join();
    /// The source, for its name and counters once the thread has ended.
    const capture::FrameSource& source() const { return *source_; }

private:
    void run();
    /// Writes `frame` into the ring once the pace allows; false when stopped first or the write failed.
    bool deliver(const Frame& frame);

    std::unique_ptr<capture::FrameSource> source_;
    ipc::FrameRingWriter& ring_;
    FrameHandoff& handoff_;
    Pace pace_;
    std::optional<std::pair<int, int>> image_size_;
    Clock& clock_;
    ReplayPacer pacer_;
    CaptureState state_;
    std::thread thread_;
};

}  // namespace kuupvo::daemon
