// kuupvod: the kuupvo daemon. See README.md and config/README.md; `kuupvod --help` lists the flags. This file checks
// the command line and the config, runs the daemon (daemon/kuupvod.hpp) and writes the results.
#include <cstdio>
#include <string>
#include <vector>

#include <unistd.h>

#include "common/clock.hpp"
#include "common/command_line_tool.hpp"
#include "common/log.hpp"
#include "common/text_file.hpp"
#include "daemon/command_line.hpp"
#include "daemon/kuupvod.hpp"
#include "daemon/kuupvod_config.hpp"
#include "daemon/signals.hpp"

namespace {
int fail(const std::string& message, int code = 1) { return kuupvo::fail("kuupvod", message, code); }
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
    command_line->progress = command_line->progress && isatty(STDERR_FILENO);

    auto kuupvod = daemon::Kuupvod::create(std::move(*config), *command_line, monotonic_clock());
    if (!kuupvod) return fail(kuupvod.message());
    daemon::RunResults results = (*kuupvod)->run();

    int code = 0;
    if (!results.end) code = fail(results.end.message());
    const std::string& trajectory_file = command_line->trajectory_file;
    const std::size_t lines = results.trajectory.lines(command_line->trajectory_format);
    // The trajectory went to its file as the poses came; what a failed write (a full disk) missed is written
    // again here, whole.
    if (auto streamed = results.trajectory.finish_stream(); !streamed) {
        log::warn("kuupvod", streamed.message() + ": writing " + trajectory_file + " again");
        if (auto written = results.trajectory.write(trajectory_file, command_line->trajectory_format); !written)
            code = fail(written.message());
    }
    if (!trajectory_file.empty() && lines == 0) {
        // Stopped before the VO initialised, or it never did: the summary says so; no empty file is left behind.
        log::warn("kuupvod", "no processed frame has a pose: no " + trajectory_file + " written");
    } else if (!trajectory_file.empty()) {
        log::info("kuupvod", log::str("wrote ", lines, " poses to ", trajectory_file));
    }
    if (const std::string& file = command_line->summary_json_file; !file.empty()) {
        if (auto written = results.summary.write_json(file); !written) code = fail(written.message());
    }
    std::fputs(results.summary.report().c_str(), stdout);
    return code;
}
