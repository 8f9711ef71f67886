#include "tools/eval/plot.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <vector>

#include "common/log.hpp"

extern char** environ;

namespace kuupvo::eval {
namespace {

constexpr const char* kScriptName = "plot_trajectory.py";

nlohmann::json positions_json(const Trajectory& trajectory) {
    nlohmann::json out = nlohmann::json::array();
    for (const Pose& T_w_b : trajectory.poses)
        out.push_back({T_w_b.translation().x(), T_w_b.translation().y(), T_w_b.translation().z()});
    return out;
}

/// Runs argv (argv[0] looked up on PATH) and waits; its exit status, or an error when it cannot start. `quiet`
/// sends its stderr to /dev/null.
Result<int> run_and_wait(const std::vector<std::string>& args, bool quiet) {
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    if (quiet) posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, "/dev/null", O_WRONLY, 0);
    pid_t pid = 0;
    const int rc = posix_spawnp(&pid, argv[0], &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    if (rc != 0) return make_error(log::str("cannot start ", args[0], ": ", std::strerror(rc)));
    int status = 0;
    while (waitpid(pid, &status, 0) < 0)
        if (errno != EINTR) return make_error(log::str("waiting for ", args[0], ": ", std::strerror(errno)));
    if (!WIFEXITED(status)) return make_error(args[0] + " was killed by a signal");
    return WEXITSTATUS(status);
}

/// The first interpreter that can import matplotlib: $KUUPVO_PYTHON alone when set, else python3 on PATH (pyenv or
/// a venv may lack it), then Debian's /usr/bin/python3.
Result<std::string> python_with_matplotlib() {
    std::vector<std::string> interpreters = {"python3", "/usr/bin/python3"};
    if (const char* chosen = std::getenv("KUUPVO_PYTHON"); chosen && *chosen) interpreters = {chosen};
    std::string tried;
    for (const std::string& python : interpreters) {
        auto status = run_and_wait({python, "-c", "import matplotlib"}, true);
        if (status && *status == 0) return python;
        tried += "\n  " + python + ": " + (status ? std::string("no matplotlib") : status.message());
    }
    return make_error(
        "the plot needs python3 with matplotlib (Debian package python3-matplotlib; or set "
        "KUUPVO_PYTHON to an interpreter that has it); tried:" +
        tried);
}

}  // namespace

Result<std::string> find_plot_script(const std::string& executable_dir) {
    namespace fs = std::filesystem;
    std::vector<fs::path> tried;
    // Build tree: <repo>/<build...>/bin/kuupvo-eval with the script in <repo>/tools/eval; the build folder may be
    // nested (build/sanitize/bin). Installed: <prefix>/bin/kuupvo-eval with the script in <prefix>/share/kuupvo.
    tried.push_back(fs::path(executable_dir) / ".." / "share" / "kuupvo" / kScriptName);
    fs::path dir = fs::path(executable_dir);
    for (int up = 0; up < 4 && dir.has_parent_path() && dir != dir.parent_path(); ++up) {
        dir = dir.parent_path();
        tried.push_back(dir / "tools" / "eval" / kScriptName);
    }
    std::string list;
    for (const fs::path& candidate : tried) {
        if (fs::is_regular_file(candidate)) return fs::weakly_canonical(candidate).string();
        list += "\n  " + candidate.lexically_normal().string();
    }
    return make_error(std::string("plot script ") + kScriptName + " not found; tried:" + list);
}

Status write_plot(const EvalReport& report, const std::string& png_file, const std::string& script,
                  const std::string& title) {
    auto python = python_with_matplotlib();
    if (!python) return python.error();
    const std::string data_file = png_file + ".plot-data.json";
    {
        nlohmann::json data = {{"title", title},
                               {"align", std::string(align_mode_name(report.options.align))},
                               {"reference", positions_json(report.aligned.ref)},
                               {"estimate", positions_json(report.aligned.est)},
                               {"ape_translation_m", report.ape_translation_per_pose},
                               {"ape_rmse_m", report.ape_translation_m.rmse}};
        std::ofstream out(data_file);
        out << data.dump();
        out.close();
        if (!out) return make_error(data_file + ": cannot write the plot data");
    }
    auto status = run_and_wait({*python, script, data_file, png_file}, false);
    std::error_code ignored;
    std::filesystem::remove(data_file, ignored);
    if (!status) return status.error();
    if (*status != 0)
        return make_error(
            log::str(script, " could not draw ", png_file, " (exit status ", *status, "; its message is above)"));
    return {};
}

}  // namespace kuupvo::eval
