#pragma once
// What kuupvod tells the world about its loop, apart from the poses: VO_STATUS and the sd_notify STATUS= line once
// per status period, READY=1 (after the first processed frame, or once a live camera is known to be missing, as the
// daemon then runs and reports camera_lost instead of a start that systemd would time out), WATCHDOG=1 only while
// the loop makes progress, STOPPING=1 at the end; and in the log and the summary what a frame's result means for a
// person: why frames are not tracked (rate-limited), poses withheld until the scale's first measurement, slip
// episodes. The VO loop (vo_loop.hpp) hands it every processed frame and ticks it while it waits.
//
// One thread calls everything here; time comes in as `now`, so tests run it on a fake clock.
#include <cstdint>
#include <optional>
#include <string>

#include "common/log.hpp"
#include "common/timestamp.hpp"
#include "daemon/annotation_worker.hpp"
#include "daemon/capture_thread.hpp"
#include "daemon/frame_budget.hpp"
#include "daemon/loop_status.hpp"
#include "daemon/process_stats.hpp"
#include "daemon/run_summary.hpp"
#include "daemon/systemd_notify.hpp"
#include "ipc/lcm_publisher/lcm_publisher.hpp"
#include "vo/pipeline.hpp"

namespace kuupvo::daemon {

class LoopReporter {
public:
    /// `lcm` is nullptr when LCM is off; everything must outlive the reporter. `status_hz` is lcm.status_hz.
    LoopReporter(SystemdNotifier& notifier, ipc::LcmPublisher* lcm, RunSummary& summary, const FrameBudget& budget,
                 double status_hz, Timestamp started);

    /// What the capture thread last said.
    void update_capture(const CaptureState& capture) { capture_ = capture; }
    /// A processed frame: its result, why it was not tracked (empty when it was), and its latency to the pose's
    /// publication. The first one sends READY=1.
    void frame_processed(const vo::Odometry& odometry, const std::string& untracked_reason, double latency_ms,
                         Timestamp now);
    /// The wheel readings the wheel feed left out so far (wheel_feed.hpp), added to the scale stage's count.
    void set_wheel_feed_rejected(std::uint64_t rejected) { wheel_feed_rejected_ = rejected; }
    /// A failed LCM publication (counted, warned about at most every few seconds).
    void publish_failed(const std::string& message, Timestamp now);

    /// VO_STATUS and STATUS= when a status period is over (the first call reports at once), WATCHDOG=1 when due and
    /// the loop made progress since the last ping. Call it after every frame and while waiting.
    void tick(Timestamp now);
    /// A config reload's lcm.status_hz: the next status comes one new period after the last one.
    void set_status_hz(double status_hz);
    /// The last status report (state stopping) and STOPPING=1; a slip episode still on ends here.
    void finish(Timestamp now);
    /// The scale stage's state after the last frame (its defaults before any frame or with vo.scale off).
    vo::MetricOdometry last_scale() const { return last_scale_.value_or(vo::MetricOdometry{}); }
    /// The preview whose counts VO_STATUS carries (it must outlive the reporter); nullptr: none.
    void watch_preview(const AnnotationWorker* preview) { preview_ = preview; }
    /// Totals since start, one line, for SIGUSR1.
    std::string statistics(Timestamp now) const;

private:
    void publish_status(Timestamp now, DaemonState state);
    void note_scale(const vo::Odometry& odometry);
    void send_ready(const char* why);

    SystemdNotifier& notifier_;
    ipc::LcmPublisher* lcm_;
    RunSummary& summary_;
    const FrameBudget& budget_;
    std::int64_t status_period_ns_;
    Timestamp started_;
    StatusPeriod period_;
    std::optional<Timestamp> next_status_;
    ProcessStats process_stats_;
    CaptureState capture_;
    bool ready_sent_ = false;

    std::optional<vo::TrackingState> last_state_;  ///< as published
    int last_features_ = 0;
    int last_inliers_ = 0;
    std::string last_keyframe_rule_;
    std::optional<vo::MetricOdometry> last_scale_;
    std::uint64_t wheel_feed_rejected_ = 0;
    std::uint64_t frames_awaiting_scale_ = 0;  ///< tracked frames withheld so far for want of a first scale
    std::optional<Timestamp> slip_started_;    ///< capture time of the first frame of the slip episode on
    Timestamp last_slip_frame_;                ///< capture time of the last frame seen slipping

    const AnnotationWorker* preview_ = nullptr;
    std::uint64_t publish_failures_ = 0;
    log::Throttle publish_warnings_{5.0};
    log::Throttle untracked_reports_{5.0};
};

}  // namespace kuupvo::daemon
