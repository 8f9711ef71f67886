#pragma once
// Draws the annotated frame (vo/annotation/annotated_frame.hpp) on a thread of its own and hands it to a sink (the
// preview on LCM, an annotated replay's video or PNG folder), so that neither drawing nor encoding nor writing runs
// on the VO thread's budget. The VO loop offers each processed frame; the worker takes a copy of the result and the
// image only when a frame is due (`min_interval_s` since the last one taken) and it is idle. When it is still busy:
//   drop  the due frame is dropped and counted (the preview); the thread runs at the lowest CPU priority, so that it
//         only ever takes what the VO and capture threads leave over;
//   wait  the offer waits for it (an annotated replay, which wants every frame); the thread runs at normal priority,
//         as the loop waits for it.
//
//     AnnotationWorker preview("preview", 640, 0.5, AnnotationWorker::WhenBusy::drop, sink);
//     preview.offer(odometry, frame.image, now);    // per processed frame, on the VO thread
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include <opencv2/core.hpp>

#include "common/log.hpp"
#include "common/result.hpp"
#include "common/timestamp.hpp"
#include "vo/pipeline.hpp"

namespace kuupvo::daemon {

class AnnotationWorker {
public:
    /// Runs on the worker's thread with each annotated frame (8-bit BGR) and the result it shows. An error is
    /// counted and logged (rate-limited); the worker goes on.
    using Sink = std::function<Status(const vo::Odometry& odometry, const cv::Mat& annotated)>;
    enum class WhenBusy { drop, wait };
    enum class Offer { not_due, taken, dropped };

    struct Counters {
        std::uint64_t taken = 0;    ///< frames handed to the worker
        std::uint64_t dropped = 0;  ///< frames that were due while the worker was busy
        std::uint64_t written = 0;  ///< frames the sink took
        std::uint64_t failed = 0;   ///< frames that could not be drawn or that the sink refused
    };

    /// `name` for the log; `width` of the annotated frame [px]; `min_interval_s` between frames taken (0: all).
    AnnotationWorker(std::string name, int width, double min_interval_s, WhenBusy when_busy, Sink sink);
    /// Finishes the frame in work, then stops the thread.
    ~AnnotationWorker();
    AnnotationWorker(const AnnotationWorker&) = delete;
    AnnotationWorker& operator=(const AnnotationWorker&) = delete;

    /// `camera_image` is drawn on when the pipeline's view is empty (a frame that failed before its features).
    Offer offer(const vo::Odometry& odometry, const cv::Mat& camera_image, Timestamp now);
    /// Waits until the frame in work, if any, is done.
    void drain();
    Counters counters() const;

private:
    void run();

    std::string name_;
    int width_;
    std::int64_t min_interval_ns_;
    WhenBusy when_busy_;
    Sink sink_;
    std::optional<Timestamp> last_taken_;  // VO thread only

    mutable std::mutex mutex_;
    std::condition_variable changed_;
    bool busy_ = false;  // a frame waits in pending_ or is in work
    bool stop_ = false;
    // The frame handed over; the worker swaps it with its own so that the buffers' memory is reused.
    vo::Odometry pending_;
    cv::Mat pending_image_;
    Counters counters_;
    log::Throttle failures_{10.0};
    std::thread thread_;
};

}  // namespace kuupvo::daemon
