// kuupvo-feed: plays a recorded sequence into a V4L2 output device (v4l2loopback) at the sequence's own frame
// rate, so that kuupvod reads it from a real /dev/videoN as it would read a camera. Writes down when each frame
// went out (CLOCK_MONOTONIC, the clock of kuupvod's live poses) beside its time in the sequence, which pairs the
// poses with the ground truth. See --help.
#include <cerrno>
#include <cstdio>
#include <ctime>
#include <optional>
#include <string>
#include <vector>

#include "capture/replay/open_replay.hpp"
#include "common/clock.hpp"
#include "common/command_line_tool.hpp"
#include "common/log.hpp"
#include "tools/feed/v4l2_output.hpp"

namespace {

const char* const kUsage =
    "usage: kuupvo-feed --device DEV --sequence PATH [--format F] [--first N] [--count N] [--times-log FILE]\n"
    "\n"
    "  --device DEV       the V4L2 output device (a v4l2loopback node, e.g. /dev/video0)\n"
    "  --sequence PATH    a dataset kuupvod can replay (kuupvo-synth folder, KITTI, TUM, EuRoC, image folder)\n"
    "  --format F         its layout, as replay.format: auto (default), kitti, euroc, tum, folder, synthetic\n"
    "  --first N          start at frame N of the sequence (default 0)\n"
    "  --count N          write at most N frames (default: to the end)\n"
    "  --times-log FILE   one line per frame written: 'monotonic_ns sequence_time_s frame_index'\n"
    "\n"
    "Frames go out as GREY at the sequence's image size, each when it is due by the sequence's timestamps.\n"
    "SIGTERM or SIGINT stops after the current frame; closing the device is what a reader sees as the camera\n"
    "going away.\n";

int fail(const std::string& message, int code = 1) { return kuupvo::fail("kuupvo-feed", message, code); }

/// Sleeps until `due` on CLOCK_MONOTONIC; false when a stop was requested first.
bool sleep_until(kuupvo::Timestamp due) {
    timespec until{};
    until.tv_sec = static_cast<time_t>(due.ns / 1'000'000'000);
    until.tv_nsec = static_cast<long>(due.ns % 1'000'000'000);
    while (!kuupvo::stop_requested()) {
        const int rc = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &until, nullptr);
        if (rc == 0) return true;
        if (rc != EINTR) return false;
    }
    return false;
}

bool parse_count(const std::string& text, long long& out) {
    char* end = nullptr;
    errno = 0;
    out = std::strtoll(text.c_str(), &end, 10);
    return errno == 0 && end != text.c_str() && *end == '\0' && out >= 0;
}

}  // namespace

int main(int argc, char** argv) {
    using namespace kuupvo;
    std::string device, sequence, times_log;
    capture::ReplayConfig replay;
    long long first = 0, count = -1;
    const std::vector<std::string> args(argv + 1, argv + argc);
    for (std::size_t i = 0; i < args.size(); ++i) {
        const std::string& arg = args[i];
        const bool has_value = i + 1 < args.size();
        if (arg == "--help" || arg == "-h") {
            std::fputs(kUsage, stdout);
            return 0;
        } else if ((arg == "--device" || arg == "--sequence" || arg == "--times-log") && has_value) {
            (arg == "--device" ? device : arg == "--sequence" ? sequence : times_log) = args[++i];
        } else if (arg == "--format" && has_value) {
            if (!config::value_of(args[++i], capture::kReplayFormatNames, replay.format))
                return fail("--format: '" + args[i] + "' is not a replay format\n" + kUsage, 2);
        } else if ((arg == "--first" || arg == "--count") && has_value) {
            if (!parse_count(args[++i], arg == "--first" ? first : count))
                return fail(arg + ": '" + args[i] + "' is not a frame count\n" + kUsage, 2);
        } else {
            return fail("unknown argument or missing value: '" + arg + "'\n" + kUsage, 2);
        }
    }
    if (device.empty() || sequence.empty())
        return fail(std::string("--device and --sequence are needed\n") + kUsage, 2);

    auto source = capture::open_replay(sequence, replay);
    if (!source) return fail(source.message());
    std::FILE* log_file = nullptr;
    if (!times_log.empty()) {
        log_file = std::fopen(times_log.c_str(), "w");
        if (!log_file) return fail(times_log + ": cannot be created");
    }
    kuupvo::stop_on_sigint_and_sigterm();

    std::unique_ptr<feed::V4l2Output> output;
    std::optional<Timestamp> first_stamp, origin;
    long long index = -1, written = 0;
    Frame frame;
    int code = 0;
    while (!kuupvo::stop_requested() && (count < 0 || written < count)) {
        auto next = (*source)->next(frame);
        if (!next) {
            code = fail(next.message());
            break;
        }
        if (*next == capture::NextFrame::end_of_stream) break;
        if (++index < first) continue;
        // The device takes the size of the first frame; the sequence's frames all have it.
        if (!output) {
            auto opened = feed::V4l2Output::open(device, frame.image.cols, frame.image.rows,
                                                 (*source)->nominal_fps().value_or(replay.fps));
            if (!opened) {
                code = fail(opened.message());
                break;
            }
            output = std::move(*opened);
            first_stamp = frame.capture_time;
            origin = kuupvo::monotonic_clock().now();
        }
        if (!sleep_until(Timestamp::from_ns(origin->ns + (frame.capture_time.ns - first_stamp->ns)))) break;
        if (auto sent = output->write(frame.image); !sent) {
            code = fail(sent.message());
            break;
        }
        ++written;
        if (log_file) {
            std::fprintf(log_file, "%lld %.9f %lld\n", static_cast<long long>(kuupvo::monotonic_clock().now().ns),
                         frame.capture_time.seconds(), index);
            std::fflush(log_file);  // a feeder that is killed leaves every line it wrote
        }
    }
    if (log_file) std::fclose(log_file);
    std::fprintf(stderr, "kuupvo-feed: %lld frames written to %s%s\n", written, device.c_str(),
                 kuupvo::stop_requested() ? " (stopped)" : "");
    return code;
}
