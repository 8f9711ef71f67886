#pragma once
// The VO loop of kuupvod (DESIGN.md: the budgeted loop). It always takes the newest frame from the frame ring; the
// frames between that one and the one before were dropped, and FrameBudget counts them. Each taken frame goes
// through the pipeline within the loop's budget (overruns counted, load shed when configured), into the trajectory
// and the summary, and out as VO_POSE; then a new keyframe's bundle adjustment runs (vo::Pipeline::refine_map), so
// that it delays no pose but the next frame's at most, and its time counts in the frame's budget and motion stage.
// Once per status period it reports VO_STATUS and an sd_notify STATUS= line, and it pings the systemd watchdog only
// while frames get processed.
//
// One thread calls everything here. Time comes from the clock it is given (the pipeline's work is measured
// between two readings of it) or as `now`, so tests run it on a fake clock.
#include <cstdint>
#include <functional>
#include <optional>
#include <string>

#include "common/frame.hpp"
#include "common/log.hpp"
#include "common/timestamp.hpp"
#include "daemon/capture_thread.hpp"
#include "daemon/frame_budget.hpp"
#include "daemon/loop_status.hpp"
#include "daemon/process_stats.hpp"
#include "daemon/run_summary.hpp"
#include "daemon/trajectory_recorder.hpp"
#include "daemon/wheel_feed.hpp"
#include "daemon/systemd_notify.hpp"
#include "ipc/frame_ring/frame_ring.hpp"
#include "ipc/lcm_publisher/lcm_publisher.hpp"
#include "vo/pipeline.hpp"

namespace kuupvo::daemon {

/// Where the loop's results go; all must outlive the loop.
struct VoLoopSinks {
    ipc::LcmPublisher* lcm = nullptr;  ///< nullptr: LCM is off (lcm.enabled false)
    SystemdNotifier& notifier;
    TrajectoryRecorder& trajectory;
    RunSummary& summary;
};

/// The metric scale beside the pipeline (vo.scale.enabled): the estimator and, when there is one, the feed of
/// wheel readings; both must outlive the loop. Without an estimator the poses stay in VO units.
struct VoLoopScale {
    vo::ScaleEstimator* estimator = nullptr;
    WheelFeed* wheels = nullptr;
};

/// Where a frame's latency (to its pose's publication) is counted from.
enum class LatencyOrigin {
    ring_write,    ///< when the capture thread wrote it into the ring: replay, whose stamps are the dataset's clock
    capture_time,  ///< its exposure: a live camera, whose stamps are CLOCK_MONOTONIC as the loop's clock is
};

class VoLoop {
public:
    using Clock = std::function<Timestamp()>;

    /// `ring` is read from its first frame on (ring index 0); `status_hz` is lcm.status_hz.
    VoLoop(ipc::FrameRingReader& ring, vo::Pipeline& pipeline, FrameBudget budget, double status_hz, VoLoopSinks sinks,
           Clock clock, VoLoopScale scale = {}, LatencyOrigin latency_origin = LatencyOrigin::ring_write);

    /// What the capture thread last said: the camera link for the state, a reconnection to reset tracking at.
    void update_capture(const CaptureState& capture);

    /// Processes the newest frame in the ring if it is one the loop has not taken yet; true when it did. The first
    /// processed frame sends READY=1.
    bool process_newest();

    /// VO_STATUS and STATUS= when a status period is over (the first call reports at once), WATCHDOG=1 when due and
    /// the loop made progress since the last ping: frames processed, or the capture thread still trying a camera
    /// that is away. READY=1 also comes once a live camera is known to be missing, as the daemon then runs and
    /// reports camera_lost instead of a start that systemd would time out and restart. Call it after every frame
    /// and while waiting.
    void tick(Timestamp now);

    /// The live part of a config reload: the loop block and lcm.status_hz. Fails (changing nothing) when the new
    /// loop block cannot be used.
    Status apply(const LoopConfig& loop, double status_hz);

    /// The last status report (state stopping) and STOPPING=1; a slip episode still on ends here.
    void finish(Timestamp now);

    /// Totals since start, one line, for SIGUSR1.
    std::string statistics(Timestamp now) const;

    /// Ring frames up to this count were taken or dropped.
    std::uint64_t frames_consumed() const { return frames_consumed_; }
    const FrameBudget& budget() const { return budget_; }

private:
    void process(std::uint64_t ring_index);
    void publish_status(Timestamp now, ipc::DaemonState state);
    void set_pipeline_load();
    /// The metric pose of this frame, its slip on LCM and the slip episodes in the summary.
    const vo::Odometry& apply_scale(const vo::Odometry& odometry);
    void send_ready(const char* why);

    ipc::FrameRingReader& ring_;
    vo::Pipeline& pipeline_;
    FrameBudget budget_;
    std::int64_t status_period_ns_;
    VoLoopSinks sinks_;
    Clock clock_;
    VoLoopScale scale_;
    LatencyOrigin latency_origin_;

    Frame frame_;                          ///< reused for every read
    std::uint64_t frames_consumed_ = 0;
    CaptureState capture_;
    std::optional<std::uint64_t> reset_for_reconnect_at_;  ///< the reconnection the pipeline was last reset for
    std::optional<vo::TrackingState> last_state_;
    int last_features_ = 0;
    int last_inliers_ = 0;
    std::string last_keyframe_rule_;
    int applied_load_level_ = 0;
    vo::Odometry metric_odometry_;                 ///< the pipeline's odometry with the metric pose
    std::uint64_t frames_awaiting_scale_ = 0;      ///< tracked frames withheld so far for want of a first scale
    std::optional<Timestamp> slip_started_;        ///< capture time of the first frame of the slip episode on
    Timestamp last_slip_frame_;                    ///< capture time of the last frame seen slipping
    bool ready_sent_ = false;

    Timestamp started_;
    StatusPeriod period_;
    std::optional<Timestamp> next_status_;
    ProcessStats process_stats_;
    std::uint64_t publish_failures_ = 0;
    log::Throttle publish_warnings_{5.0};
    log::Throttle untracked_reports_{5.0};
    log::Throttle refine_warnings_{5.0};
};

}  // namespace kuupvo::daemon
