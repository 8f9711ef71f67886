// kuupvod: the kuupvo daemon. See README.md and config/README.md; `kuupvod --help` lists the flags. The run itself
// is daemon/service.cpp; this file checks the command line and the config, opens the source (a replayed dataset, or
// the camera of the capture block) and the pipeline, and writes the results.
#include <cstdio>
#include <string>
#include <vector>

#include <unistd.h>

#include "capture/live/open_live_source.hpp"
#include "capture/live/reconnecting_source.hpp"
#include "capture/replay/open_replay.hpp"
#include "common/command_line_tool.hpp"
#include "common/log.hpp"
#include "common/text_file.hpp"
#include "daemon/command_line.hpp"
#include "daemon/kuupvod_config.hpp"
#include "daemon/run_summary.hpp"
#include "daemon/service.hpp"
#include "daemon/signals.hpp"
#include "daemon/trajectory_recorder.hpp"
#include "vo/pipeline.hpp"

namespace {

int fail(const std::string& message, int code = 1) { return kuupvo::fail("kuupvod", message, code); }

/// The camera of the capture block. It is not opened here: the source opens it in the capture thread and retries
/// while it is missing, so a camera that is absent at start is reported like a lost one.
kuupvo::Result<std::unique_ptr<kuupvo::capture::FrameSource>> open_camera(const kuupvo::daemon::KuupvodConfig& config) {
    using namespace kuupvo;
    const capture::CaptureConfig& capture = config.capture;
    if (capture.kind == capture::CaptureKind::replay) {
        return make_error("capture.kind is replay: give --replay PATH to replay a dataset, or set capture.kind to "
                          "v4l2 or libcamera to run a camera");
    }
    // The calibration belongs to one camera mode (config/README.md: IMX219-160 modes).
    if (capture.width != config.camera.width || capture.height != config.camera.height) {
        return make_error(log::str("capture.width x capture.height (", capture.width, "x", capture.height,
                                   ") differs from camera.width x camera.height (", config.camera.width, "x",
                                   config.camera.height, "): the calibration must be of the mode the camera runs"));
    }
    return capture::open_live_source(capture);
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
    for (const std::string* file : {&command_line->trajectory_file, &command_line->summary_json_file}) {
        if (file->empty()) continue;
        if (auto writable = check_writable(*file); !writable) return fail(writable.message());
    }
    // Before any thread of kuupvod's own starts, so that each inherits the mask and the loop alone takes the signals.
    daemon::claim_daemon_signals();

    auto source = command_line->replay_path.empty() ? open_camera(*config)
                                                    : capture::open_replay(command_line->replay_path, config->replay);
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
    if (const std::string& file = command_line->summary_json_file; !file.empty()) {
        if (auto written = write_text_file(file, summary.to_json().dump(2) + "\n"); !written) code = fail(written.message());
    }
    std::fputs(summary.report().c_str(), stdout);
    return code;
}
