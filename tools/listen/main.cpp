// kuupvo-listen: prints what kuupvod publishes on LCM (VO_STATUS, and VO_POSE with --poses) and, at the end,
// whether its counts add up. A C++ consumer for machines without LCM's Python module (Debian 12), used by
// `make demo`; see --help.
#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "common/command_line_tool.hpp"
#include "common/trajectory/trajectory_io.hpp"
#include "daemon/kuupvod_config.hpp"
#include "ipc/lcm_publisher/lcm_publisher.hpp"
#include "ipc/lcm_subscriber/receive_check.hpp"
#include "ipc/lcm_subscriber/vo_subscriber.hpp"
#include "tools/listen/listen_tally.hpp"

namespace {

const char* const kUsage =
    "usage: kuupvo-listen [--config FILE] [--lcm-url URL] [--poses] [--until-stopping] [--idle-timeout S]\n"
    "                     [--ready-file FILE] [--trajectory FILE]\n"
    "\n"
    "  --config FILE       kuupvod's config: its lcm block names the URL and the channels\n"
    "  --lcm-url URL       listen here instead (then lcm.url, $LCM_DEFAULT_URL, udpm://239.255.76.67:7667?ttl=0)\n"
    "  --poses             print every pose, not only the status messages\n"
    "  --until-stopping    end when kuupvod's last status (state stopping) arrives; exit 1 unless the counts add\n"
    "                      up and one pose came per processed frame\n"
    "  --idle-timeout S    end after S seconds without a message (default: wait until Ctrl-C)\n"
    "  --ready-file FILE   create FILE once subscribed, so a script can start kuupvod after it\n"
    "  --trajectory FILE   at the end, write the tracked poses (state tracking) as a TUM trajectory T_w_c, stamped\n"
    "                      with their capture times\n";

int fail(const std::string& message, int code = 1) { return kuupvo::fail("kuupvo-listen", message, code); }

struct Options {
    std::string config_file, lcm_url, ready_file, trajectory_file;
    bool poses = false, until_stopping = false;
    double idle_timeout_s = 0;
};

}  // namespace

int main(int argc, char** argv) {
    using namespace kuupvo;
    Options options;
    const std::vector<std::string> args(argv + 1, argv + argc);
    for (std::size_t i = 0; i < args.size(); ++i) {
        const std::string& arg = args[i];
        const bool has_value = i + 1 < args.size();
        if (arg == "--help" || arg == "-h") {
            std::fputs(kUsage, stdout);
            return 0;
        } else if (arg == "--poses") {
            options.poses = true;
        } else if (arg == "--until-stopping") {
            options.until_stopping = true;
        } else if ((arg == "--config" || arg == "--lcm-url" || arg == "--ready-file" || arg == "--trajectory") &&
                   has_value) {
            (arg == "--config"       ? options.config_file
             : arg == "--lcm-url"    ? options.lcm_url
             : arg == "--ready-file" ? options.ready_file
                                     : options.trajectory_file) = args[++i];
        } else if (arg == "--idle-timeout" && has_value) {
            char* end = nullptr;
            options.idle_timeout_s = std::strtod(args[++i].c_str(), &end);
            if (*end != '\0' || !(options.idle_timeout_s > 0))
                return fail("--idle-timeout: '" + args[i] + "' is not a positive number of seconds\n" + kUsage, 2);
        } else {
            return fail("unknown argument or missing value: '" + arg + "'\n" + kUsage, 2);
        }
    }

    auto config = daemon::load_config(options.config_file);
    if (!config) return fail(config.message());
    const std::string url = ipc::resolve_lcm_url(options.lcm_url.empty() ? config->lcm.url : options.lcm_url);
    lcm::LCM lcm(url);
    if (!lcm.good()) return fail("LCM cannot open '" + url + "'");
    if (auto receives = ipc::check_lcm_receives(lcm, url); !receives) return fail(receives.message());

    listen::ListenTally tally;
    Trajectory tracked;
    ipc::VoSubscriber subscriber(lcm, config->lcm.channels,
                                 {[&](const kuupvo::pose_t& pose) {
                                      tally.add(pose);
                                      if (pose.tracking_state == kuupvo::pose_t::STATE_TRACKING &&
                                          (tracked.empty() || pose.capture_time_us * 1000 > tracked.stamps.back().ns)) {
                                          tracked.poses.push_back(listen::T_w_c_of(pose));
                                          tracked.stamps.push_back(Timestamp::from_ns(pose.capture_time_us * 1000));
                                      }
                                      if (options.poses) std::printf("VO_POSE   %s\n", listen::pose_text(pose).c_str());
                                  },
                                  [&](const kuupvo::status_t& status) {
                                      tally.add(status);
                                      std::printf("VO_STATUS %s\n", listen::status_text(status).c_str());
                                      std::fflush(stdout);
                                  }});
    kuupvo::stop_on_sigint_and_sigterm();
    if (!options.ready_file.empty() && !std::ofstream(options.ready_file))
        return fail(options.ready_file + ": cannot be created");
    std::fprintf(stderr, "kuupvo-listen: listening on %s (%s, %s)\n", url.c_str(), config->lcm.channels.pose.c_str(),
                 config->lcm.channels.status.c_str());

    constexpr int kWaitMs = 100;
    double idle_s = 0;
    while (!kuupvo::stop_requested()) {
        const int handled = lcm.handleTimeout(kWaitMs);
        if (handled < 0 && !kuupvo::stop_requested()) return fail("LCM stopped delivering messages from " + url);
        idle_s = handled > 0 ? 0.0 : idle_s + kWaitMs * 1e-3;
        if (options.until_stopping && tally.stopping_seen()) break;
        if (options.idle_timeout_s > 0 && idle_s >= options.idle_timeout_s) break;
    }
    std::fputs(tally.report().c_str(), stdout);
    if (!options.trajectory_file.empty()) {
        if (tracked.empty()) return fail("no tracked pose arrived: nothing written to " + options.trajectory_file);
        if (auto written = write_tum(options.trajectory_file, tracked); !written) return fail(written.message());
        std::printf("  %zu tracked poses written to %s\n", tracked.size(), options.trajectory_file.c_str());
    }
    if (subscriber.undecodable() > 0)
        std::printf("  %llu messages on these channels did not decode\n",
                    static_cast<unsigned long long>(subscriber.undecodable()));
    if (options.until_stopping && !tally.stopping_seen()) return fail("kuupvod's last status never came");
    return tally.disagreements().empty() ? 0 : 1;
}
