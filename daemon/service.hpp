#pragma once
// kuupvod's run (DESIGN.md: data flow): the capture thread writes every frame of the source into the frame ring,
// the VO loop (this thread) takes the newest, runs the pipeline within its budget and publishes on LCM, systemd
// hears READY/STATUS/WATCHDOG/STOPPING, and signals are taken between frames: SIGTERM/SIGINT stop, SIGHUP reloads
// the config, SIGUSR1 logs statistics.
#include <memory>

#include "capture/frame_source.hpp"
#include "common/camera_calibration.hpp"
#include "common/result.hpp"
#include "daemon/command_line.hpp"
#include "daemon/kuupvod_config.hpp"
#include "daemon/run_summary.hpp"
#include "daemon/trajectory_recorder.hpp"
#include "vo/pipeline.hpp"

namespace kuupvo::daemon {

/// Runs until the source ends or fails, or SIGTERM/SIGINT arrives. claim_daemon_signals() must have run first.
/// `config` is the one the source and pipeline were made from (command-line overrides applied), `calibration` the
/// one the pipeline uses (it sizes the ring's slots). The trajectory and summary hold every processed frame, also
/// when the run ends with an error. Opens LCM (when lcm.enabled) before it creates the ring, and fails without
/// touching the ring when another live process writes it.
/// Returns the source, ring or LCM error that ended or prevented the run; a stop by signal is a success.
Status run_service(std::unique_ptr<capture::FrameSource> source, const CameraCalibration& calibration,
                   KuupvodConfig config, const CommandLine& command_line, vo::Pipeline& pipeline,
                   TrajectoryRecorder& trajectory, RunSummary& summary);

}  // namespace kuupvo::daemon
