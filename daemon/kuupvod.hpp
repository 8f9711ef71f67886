#pragma once
// kuupvod assembled in one place (DESIGN.md: data flow). Kuupvod::create opens everything a run needs: the frame
// source (a replayed dataset, or the capture block's camera), the pipeline, LCM, the frame ring and the wheel
// odometry feed. run() then lets the capture thread write every frame of the source into the ring while the VO loop
// (this thread) takes the newest, runs the pipeline within its budget and publishes on LCM, systemd hears
// READY/STATUS/WATCHDOG/STOPPING, and signals are taken between frames: SIGTERM/SIGINT stop, SIGHUP reloads the
// config, SIGUSR1 logs statistics.
//
//     daemon::claim_daemon_signals();                        // before any thread starts
//     auto daemon = daemon::Kuupvod::create(config, command_line, monotonic_clock());
//     daemon::RunResults results = (*daemon)->run();
#include <memory>

#include "capture/frame_source.hpp"
#include "common/camera_calibration.hpp"
#include "common/clock.hpp"
#include "common/result.hpp"
#include "daemon/annotation_worker.hpp"
#include "daemon/command_line.hpp"
#include "daemon/frame_budget.hpp"
#include "daemon/frame_inputs.hpp"
#include "daemon/kuupvod_config.hpp"
#include "daemon/run_summary.hpp"
#include "daemon/trajectory_recorder.hpp"
#include "daemon/wheel_feed.hpp"
#include "ipc/frame_ring/frame_ring.hpp"
#include "ipc/lcm_publisher/lcm_publisher.hpp"
#include "vo/pipeline.hpp"

namespace kuupvo::daemon {

/// What a run leaves: every processed frame's pose and the summary, also when the run ended with an error.
struct RunResults {
    Status end;  ///< the source or ring error that ended the run; a stop by signal or the source's end is ok
    TrajectoryRecorder trajectory;
    RunSummary summary;
};

class Kuupvod {
public:
    /// `config` with the command line's overrides applied. Fails, naming the part, when the source, the
    /// calibration, the pipeline, the loop block, LCM, the ring (another live process writes it: nothing of it is
    /// touched) or the wheel feed cannot be had. `clock` must outlive the daemon.
    static Result<std::unique_ptr<Kuupvod>> create(KuupvodConfig config, const CommandLine& command_line, Clock& clock);

    /// Runs until the source ends or fails, or SIGTERM/SIGINT arrives.
    RunResults run();

private:
    Kuupvod(KuupvodConfig config, CommandLine command_line, Clock& clock)
        : config_(std::move(config)), command_line_(std::move(command_line)), clock_(clock) {}
    Status open_source();
    /// --as-recorded: the recording's vo and camera blocks and its frames as the live daemon processed them.
    Status open_as_recorded();
    Status open_outputs();
    /// kuupvo.config_t: the effective config and the calibration in use.
    void publish_config();

    KuupvodConfig config_;
    CommandLine command_line_;
    Clock& clock_;
    std::unique_ptr<capture::FrameSource> source_;
    CameraCalibration calibration_;
    std::unique_ptr<vo::Pipeline> pipeline_;
    std::optional<FrameBudget> budget_;
    std::unique_ptr<ipc::LcmPublisher> lcm_;
    std::unique_ptr<ipc::FrameRingWriter> ring_writer_;
    std::unique_ptr<ipc::FrameRingReader> ring_reader_;
    std::unique_ptr<WheelFeed> wheels_;
    std::vector<FrameInputs> recorded_inputs_;  ///< --as-recorded only
    std::unique_ptr<AnnotationWorker> preview_;
    std::unique_ptr<AnnotationWorker> annotated_replay_;
};

}  // namespace kuupvo::daemon
