#include "daemon/command_line.hpp"

namespace kuupvo::daemon {

const char* usage() {
    return "usage: kuupvod [--config FILE] [--print-config] [--lcm-url URL] [--summary-json OUT]\n"
           "       kuupvod [--config FILE] --replay PATH [--pace fast|realtime | --as-recorded] [--trajectory OUT]\n"
           "               [--trajectory-format tum|kitti] [--lcm-url URL] [--summary-json OUT] [--no-progress]\n"
           "               [--annotated-video OUT]\n"
           "\n"
           "  Without --replay it runs the camera of the config's capture block (capture.kind v4l2 or libcamera)\n"
           "  with the camera block's calibration; a missing or lost camera is retried until it comes back.\n"
           "\n"
           "  --config FILE              config file (JSON, see config/README.md); missing keys take their defaults\n"
           "  --print-config             print the effective config after defaults and exit\n"
           "  --replay PATH              replay a dataset: KITTI, EuRoC, TUM, kuupvo-synth folder, image folder or\n"
           "                             video (layout detected, or replay.format); its calibration is used when it\n"
           "                             has one, the config's camera block otherwise\n"
           "  --pace fast|realtime       fast: every frame, each as soon as the last is done (default);\n"
           "                             realtime: frames at the dataset's timestamps, and the VO loop drops\n"
           "                             those it has no time for, as on the rover\n"
           "  --as-recorded              PATH is a kuupvo-record recording: process exactly the frames the live\n"
           "                             daemon processed, with its load levels, resets and wheel readings and the\n"
           "                             recording's vo and camera blocks, for the live poses bit for bit\n"
           "  --trajectory OUT           write the estimated trajectory T_w_c (TUM: only frames with a pose;\n"
           "                             KITTI: one line per frame, the last pose carried over where none)\n"
           "  --trajectory-format F      tum (default) or kitti\n"
           "  --lcm-url URL              publish on this LCM URL instead of lcm.url (then $LCM_DEFAULT_URL,\n"
           "                             then udpm://239.255.76.67:7667?ttl=0)\n"
           "  --summary-json OUT         at the end, write the run summary as JSON: frame counts, ms per stage\n"
           "                             (mean, std, median, p99), latency to publication, CPU, peak RSS\n"
           "  --annotated-video OUT      write every processed frame annotated (features, flow, state; as the\n"
           "                             preview, preview.width wide): OUT.mp4, .avi or .mkv a video at the\n"
           "                             source's rate, anything else a new folder of PNGs (at realtime pace the\n"
           "                             loop waits for the writer, so a slow one costs frames)\n"
           "  --no-progress              no progress bar even on a terminal\n"
           "  --help                     this text\n";
}

Result<CommandLine> parse_command_line(const std::vector<std::string>& args) {
    CommandLine out;
    bool pace_given = false;
    for (std::size_t i = 0; i < args.size(); ++i) {
        const std::string& arg = args[i];
        auto value = [&](const char* what) -> Result<std::string> {
            if (i + 1 >= args.size() || args[i + 1].rfind("--", 0) == 0) return make_error(arg + " needs " + what);
            return args[++i];
        };
        if (arg == "--help" || arg == "-h") {
            out.help = true;
        } else if (arg == "--print-config") {
            out.print_config = true;
        } else if (arg == "--as-recorded") {
            out.as_recorded = true;
        } else if (arg == "--no-progress") {
            out.progress = false;
        } else if (arg == "--lcm-url") {
            auto v = value("an LCM URL");
            if (!v) return v.error();
            out.lcm_url = *v;
        } else if (arg == "--config" || arg == "--replay" || arg == "--trajectory" || arg == "--summary-json" ||
                   arg == "--annotated-video") {
            auto v = value("a path");
            if (!v) return v.error();
            (arg == "--config"            ? out.config_file
             : arg == "--replay"          ? out.replay_path
             : arg == "--trajectory"      ? out.trajectory_file
             : arg == "--annotated-video" ? out.annotated_video
                                          : out.summary_json_file) = *v;
        } else if (arg == "--pace") {
            auto v = value("fast or realtime");
            if (!v) return v.error();
            pace_given = true;
            if (*v == "fast") {
                out.pace = Pace::fast;
            } else if (*v == "realtime") {
                out.pace = Pace::realtime;
            } else {
                return make_error("--pace: '" + *v + "' is not one of: fast, realtime");
            }
        } else if (arg == "--trajectory-format") {
            auto v = value("tum or kitti");
            if (!v) return v.error();
            const auto format = parse_format(*v);
            if (!format || *format == TrajectoryFormat::euroc)
                return make_error("--trajectory-format: '" + *v + "' is not one of: tum, kitti");
            out.trajectory_format = *format;
        } else {
            return make_error("unknown argument '" + arg + "'");
        }
    }
    if (!out.trajectory_file.empty() && out.replay_path.empty())
        return make_error("--trajectory needs --replay (live trajectories go out on LCM)");
    if (out.as_recorded && out.replay_path.empty()) return make_error("--as-recorded needs --replay RECORDING");
    if (out.as_recorded && pace_given)
        return make_error("--as-recorded replays every frame the live daemon processed: --pace does not apply");
    if (!out.annotated_video.empty() && out.replay_path.empty())
        return make_error("--annotated-video needs --replay (live, the preview goes out on LCM)");
    if (out.replay_path.empty()) {
        if (pace_given) return make_error("--pace needs --replay (a camera delivers frames at its own pace)");
        out.pace = Pace::live;
    }
    return out;
}

void apply_overrides(const CommandLine& command_line, KuupvodConfig& config) {
    if (!command_line.lcm_url.empty()) config.lcm.url = command_line.lcm_url;
}

}  // namespace kuupvo::daemon
