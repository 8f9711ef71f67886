#pragma once
// kuupvod's command line.
#include <string>
#include <vector>

#include "common/result.hpp"
#include "common/trajectory/trajectory_io.hpp"
#include "daemon/kuupvod_config.hpp"

namespace kuupvo::daemon {

enum class Pace {
    fast,      ///< every frame, as fast as the pipeline goes (offline evaluation)
    realtime,  ///< frames delivered at the dataset's timestamps, so frames are dropped as on the rover
    live,      ///< a camera: each frame written as it arrives (no --replay; --pace does not apply)
};

struct CommandLine {
    std::string config_file;  ///< empty: built-in defaults
    bool print_config = false;
    bool help = false;
    std::string replay_path;      ///< a dataset folder or video; empty: live camera
    Pace pace = Pace::fast;       ///< Pace::live when there is no replay path
    std::string trajectory_file;  ///< where to write the estimated trajectory; empty: none
    TrajectoryFormat trajectory_format = TrajectoryFormat::tum;
    std::string summary_json_file;  ///< where to write the run summary as JSON at the end; empty: none
    std::string lcm_url;            ///< overrides lcm.url; empty: the config's
    bool progress = true;           ///< a progress bar when stderr is a terminal
    /// --as-recorded: replay a kuupvo-record recording exactly as the live daemon ran it (its frames, inputs and
    /// vo/camera config), at fast pace.
    bool as_recorded = false;
    std::string annotated_video;  ///< where every processed frame goes annotated (a video or a PNG folder)
};

/// Parses argv; an error names the bad argument and what was expected.
Result<CommandLine> parse_command_line(const std::vector<std::string>& args);

/// The command line's settings that override the config file's (--lcm-url), applied to `config`.
void apply_overrides(const CommandLine& command_line, KuupvodConfig& config);

/// The --help text.
const char* usage();

}  // namespace kuupvo::daemon
