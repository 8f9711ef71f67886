#pragma once
// The VO loop of kuupvod (DESIGN.md: the budgeted loop). It always takes the newest frame from the frame ring; the
// frames between that one and the one before were dropped, and FrameBudget counts them. Each taken frame gets the
// wheel readings up to its time, goes through the pipeline within the loop's budget (overruns counted, load shed
// when configured), into the trajectory and the summary, and out as VO_POSE (and VO_SLIP with wheel odometry), with
// its inputs (load level, reset, wheel readings) on VO_FRAME_INPUTS for an exact replay (frame_inputs.hpp); then
// a new keyframe's bundle adjustment runs (vo::Pipeline::refine_map), so that it delays no pose but the next
// frame's at most. What the frames mean for status, systemd and the log is the LoopReporter's (loop_reporter.hpp).
//
// One thread calls everything here; time comes from the clock it is given, so tests run it on a fake clock.
#include <cstdint>
#include <optional>

#include "common/clock.hpp"
#include "common/frame.hpp"
#include "common/log.hpp"
#include "daemon/annotation_worker.hpp"
#include "daemon/capture_thread.hpp"
#include "daemon/frame_budget.hpp"
#include "daemon/frame_inputs.hpp"
#include "daemon/loop_reporter.hpp"
#include "daemon/run_summary.hpp"
#include "daemon/trajectory_recorder.hpp"
#include "daemon/wheel_feed.hpp"
#include "ipc/frame_ring/frame_ring.hpp"
#include "ipc/lcm_publisher/lcm_publisher.hpp"
#include "vo/pipeline.hpp"

namespace kuupvo::daemon {

/// Where the loop's results go; all must outlive the loop.
struct VoLoopSinks {
    ipc::LcmPublisher* lcm = nullptr;  ///< nullptr: LCM is off (lcm.enabled false)
    TrajectoryRecorder& trajectory;
    RunSummary& summary;
    LoopReporter& reporter;
    /// Each processed frame is offered to these, after its pose is out and its work timed; nullptr: none.
    AnnotationWorker* preview = nullptr;
    AnnotationWorker* annotated_replay = nullptr;
};

/// Where a frame's latency (to its pose's publication) is counted from.
enum class LatencyOrigin {
    ring_write,    ///< when the capture thread wrote it into the ring: replay, whose stamps are the dataset's clock
    capture_time,  ///< its exposure: a live camera, whose stamps are CLOCK_MONOTONIC as the loop's clock is
};

/// What the loop feeds the pipeline and how it counts latency.
struct VoLoopOptions {
    WheelFeed* wheels = nullptr;  ///< the scale stage's wheel readings (must outlive the loop); nullptr: none
    double slip_window_s = 0;     ///< vo.scale.slip.window_s, which VO_SLIP reports
    LatencyOrigin latency_origin = LatencyOrigin::ring_write;
    /// --as-recorded: each frame's load level, reset and wheel readings as the live loop had them, in processing
    /// order (must outlive the loop); nullptr: the loop's own, from its budget and `wheels`.
    const std::vector<FrameInputs>* recorded_inputs = nullptr;
};

class VoLoop {
public:
    /// `ring` is read from its first frame on (ring index 0); `budget` is the reporter's too.
    VoLoop(ipc::FrameRingReader& ring, vo::Pipeline& pipeline, FrameBudget& budget, VoLoopSinks sinks, Clock& clock,
           VoLoopOptions options);

    /// What the capture thread last said: the camera link for the reports, a reconnection to reset tracking at.
    void update_capture(const CaptureState& capture);

    /// Processes the newest frame in the ring if it is one the loop has not taken yet; true when it did.
    bool process_newest();

    /// The live part of a config reload: the loop block. Fails (changing nothing) when it cannot be used.
    Status apply(const LoopConfig& loop);

    /// Ring frames up to this count were taken or dropped.
    std::uint64_t frames_consumed() const { return frames_consumed_; }

private:
    void process(std::uint64_t ring_index);
    /// Fills inputs_ for frame_ (the loop's own decisions, or the recorded ones) and hands them to the pipeline.
    void apply_frame_inputs(std::uint64_t ring_index);
    const FrameInputs* recorded_inputs_of(const Frame& frame);
    void publish(const vo::Odometry& odometry);
    void set_pipeline_load();

    ipc::FrameRingReader& ring_;
    vo::Pipeline& pipeline_;
    FrameBudget& budget_;
    VoLoopSinks sinks_;
    Clock& clock_;
    VoLoopOptions options_;

    Frame frame_;  ///< reused for every read
    std::uint64_t frames_consumed_ = 0;
    CaptureState capture_;
    std::optional<std::uint64_t> reset_for_reconnect_at_;  ///< the reconnection the pipeline was last reset for
    int applied_load_level_ = 0;
    FrameInputs inputs_;               ///< of the frame being processed; reused
    std::size_t recorded_cursor_ = 0;  ///< first of options_.recorded_inputs not matched yet
    log::Throttle refine_warnings_{5.0};
    log::Throttle torn_warnings_{5.0};
};

}  // namespace kuupvo::daemon
