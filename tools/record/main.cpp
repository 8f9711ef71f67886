// kuupvo-record: records a drive as kuupvod sees it, the frames from its shared-memory frame ring and its LCM
// messages, into a folder that `kuupvod --replay DIR` replays and `kuupvod --replay DIR --as-recorded` replays
// exactly as it ran live. The folder's layout is in tools/record/recording_folder.hpp; see --help.
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <string>
#include <vector>

#include "common/clock.hpp"
#include "common/command_line_tool.hpp"
#include "common/log.hpp"
#include "tools/record/recorder.hpp"

namespace {

const char* const kUsage =
    "usage: kuupvo-record --out DIR | --into PARENT [--ring NAME] [--lcm-url URL] [--every N] [--max-size GB] [--duration S]\n"
    "                     [--min-free-mb MB] [--channels REGEX]\n"
    "\n"
    "  --out DIR          the recording's folder (must not exist, or be empty); after a restart of kuupvod its\n"
    "                     next run goes into DIR-2, then DIR-3, ...\n"
    "  --into PARENT      the recording's folder is PARENT/<start time, UTC: 20261222T143005Z>\n"
    "  --ring NAME        kuupvod's frame ring, frame_ring.name (default /kuupvo-frames); waited for when absent\n"
    "  --lcm-url URL      where kuupvod publishes (default: $LCM_DEFAULT_URL, then udpm://239.255.76.67:7667?ttl=0)\n"
    "  --every N          record every Nth frame only (default 1: all; then --as-recorded cannot be exact)\n"
    "  --max-size GB      stop when the recording holds this many GB (default: no limit)\n"
    "  --duration S       stop S seconds after the first frame (default: until SIGINT or SIGTERM)\n"
    "  --min-free-mb MB   refuse to start, and stop cleanly, when the disk has less free (default 500)\n"
    "  --channels REGEX   the LCM channels to log (default VO_POSE|VO_STATUS|VO_SLIP|VO_FRAME_INPUTS|VO_CONFIG|\n"
    "                     WHEEL_ODOMETRY)\n"
    "\n"
    "  Exit status: 0 stopped (signal, --duration, --max-size), 3 stopped because the disk was nearly full,\n"
    "  1 an error, 2 a bad command line.\n";

int fail(const std::string& message, int code = 1) { return kuupvo::fail("kuupvo-record", message, code); }

bool parse_number(const std::string& text, double& out) {
    char* end = nullptr;
    out = std::strtod(text.c_str(), &end);
    return !text.empty() && end && *end == '\0';
}

/// The current UTC time as a folder name, 20261222T143005Z.
std::string start_time_name() {
    const std::time_t now = std::time(nullptr);
    std::tm utc{};
    gmtime_r(&now, &utc);
    char name[32];
    std::strftime(name, sizeof name, "%Y%m%dT%H%M%SZ", &utc);
    return name;
}

}  // namespace

int main(int argc, char** argv) {
    using namespace kuupvo;
    record::RecorderOptions options;
    const std::vector<std::string> args(argv + 1, argv + argc);
    for (std::size_t i = 0; i < args.size(); ++i) {
        const std::string& arg = args[i];
        if (arg == "--help" || arg == "-h") {
            std::fputs(kUsage, stdout);
            return 0;
        }
        if (i + 1 >= args.size()) return fail("unknown argument or missing value: '" + arg + "'\n" + kUsage, 2);
        const std::string& value = args[++i];
        double number = 0;
        const bool numeric = parse_number(value, number);
        if (arg == "--out") {
            options.out = value;
        } else if (arg == "--into") {
            options.out = std::filesystem::path(value) / start_time_name();
        } else if (arg == "--ring") {
            options.ring = value;
        } else if (arg == "--lcm-url") {
            options.lcm_url = value;
        } else if (arg == "--channels") {
            options.channels = value;
        } else if (arg == "--every" && numeric && number >= 1 && number == static_cast<std::uint32_t>(number)) {
            options.every = static_cast<std::uint32_t>(number);
        } else if (arg == "--max-size" && numeric && number > 0) {
            options.max_size_gb = number;
        } else if (arg == "--duration" && numeric && number > 0) {
            options.duration_s = number;
        } else if (arg == "--min-free-mb" && numeric && number >= 0) {
            options.min_free_mb = number;
        } else {
            return fail("bad argument '" + arg + " " + value + "'\n" + kUsage, 2);
        }
    }
    stop_on_sigint_and_sigterm();
    auto recorder = record::Recorder::create(options, monotonic_clock());
    if (!recorder) return fail(recorder.message());
    const auto end = (*recorder)->run([] { return stop_requested(); });
    if (!end) return fail(end.message());
    if (*end == record::RecordingEnd::disk_full) return fail("stopped: the disk is nearly full", 3);
    return 0;
}
