// kuupvod: the kuupvo daemon. See README.md and config/README.md; `kuupvod --help` lists the flags. The run itself
// is daemon/service.cpp; this file checks the command line and the config, opens the source and the pipeline, and
// writes the results.
#include <cstdio>
#include <string>
#include <vector>

#include <unistd.h>

#include "capture/live/reconnecting_source.hpp"
#include "capture/replay/open_replay.hpp"
#include "common/log.hpp"
#include "daemon/command_line.hpp"
#include "daemon/kuupvod_config.hpp"
#include "daemon/run_summary.hpp"
#include "daemon/service.hpp"
#include "daemon/signals.hpp"
#include "daemon/trajectory_recorder.hpp"
#include "vo/pipeline.hpp"

namespace {

int fail(const std::string& message, int code = 1) {
    std::fprintf(stderr, "kuupvod: %s\n", message.c_str());
    return code;
}

}  // namespace

int main(int argc, char** argv) {
    using namespace kuupvo;
    auto command_line = daemon::parse_command_line(std::vector<std::string>(argv + 1, argv + argc));
    if (!command_line) return fail(command_line.message() + "\n" + daemon::usage(), 2);
    if (command_line->help) {
        std::fputs(daemon::usage(), stdout);
        return 0;
    }
    // The whole config is checked before any device, file, shared memory or socket is opened.
    auto config = daemon::load_config(command_line->config_file);
    if (!config) return fail(config.message());
    daemon::apply_overrides(*command_line, *config);
    log::set_level(config->log.level);
    if (command_line->print_config) {
        std::printf("%s\n", daemon::config_to_json(*config).dump(2).c_str());
        return 0;
    }
    if (command_line->replay_path.empty())
        return fail("live capture (V4L2, libcamera) is not wired into kuupvod yet: give --replay PATH", 2);
    // Before any thread starts, so that every thread inherits the mask and the loop alone takes the signals.
    daemon::block_daemon_signals();

    auto source = capture::open_replay(command_line->replay_path, config->replay);
    if (!source) return fail(source.message());
    CameraCalibration calibration = config->camera;
    if (auto own = (*source)->calibration()) {
        calibration = *own;
        log::info("kuupvod", "using the calibration that comes with " + (*source)->name());
    } else if (!config->camera.calibrated) {
        log::warn("kuupvod", "the camera block holds placeholder intrinsics (camera.calibrated is false): poses "
                             "will be wrong until the camera is calibrated");
    }
    auto pipeline = vo::Pipeline::create(calibration, config->vo, [] { return capture::monotonic_now().ns; });
    if (!pipeline) return fail(pipeline.message());

    command_line->progress = command_line->progress && isatty(STDERR_FILENO);
    daemon::TrajectoryRecorder trajectory;
    daemon::RunSummary summary;
    const Status run = daemon::run_service(std::move(*source), calibration, *config, *command_line, **pipeline,
                                           trajectory, summary);

    int code = 0;
    if (!run) code = fail(run.message());
    const std::string& trajectory_file = command_line->trajectory_file;
    const std::size_t lines = trajectory.lines(command_line->trajectory_format);
    if (!trajectory_file.empty() && lines == 0) {
        // Stopped before the VO initialised, or it never did: the summary says so; no empty file is left behind.
        log::warn("kuupvod", "no processed frame has a pose: nothing written to " + trajectory_file);
    } else if (!trajectory_file.empty()) {
        if (auto written = trajectory.write(trajectory_file, command_line->trajectory_format); !written) {
            code = fail(written.message());
        } else {
            log::info("kuupvod", log::str("wrote ", lines, " poses to ", trajectory_file));
        }
    }
    std::fputs(summary.report().c_str(), stdout);
    return code;
}
