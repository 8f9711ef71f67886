#pragma once
// Runs a built program as a child process (fork + exec) with its stdout and stderr in files, for tests of whole
// programs: signals to it, its exit status, what it printed.
#include <optional>
#include <string>
#include <vector>

#include <sys/types.h>

namespace kuupvo::test {

/// A program of this build: $KUUPVO_BUILD/bin/NAME (build/bin/NAME when unset).
std::string built_program(const std::string& name);

/// The whole text of a file; empty when it cannot be read.
std::string read_text(const std::string& file);

class ChildProcess {
public:
    /// Starts argv[0] with the rest as arguments and this process's environment; stdout and stderr go to the
    /// files. A failed exec makes the child exit with 127. $KUUPVO_PROGRAM_RUNNER, when set, goes before argv (an
    /// emulator and its arguments, for another architecture's build).
    ChildProcess(const std::vector<std::string>& argv, const std::string& stdout_file, const std::string& stderr_file);
    /// Kills the child if it still runs.
    ~ChildProcess();
    ChildProcess(const ChildProcess&) = delete;
    ChildProcess& operator=(const ChildProcess&) = delete;

    pid_t pid() const { return pid_; }
    bool send(int signal) const;
    /// Its exit code once it has exited within `timeout_s`; nullopt when it is still running then (or it died of a
    /// signal: see killed_by()).
    std::optional<int> wait_exit(double timeout_s);
    /// The signal that ended it, or 0.
    int killed_by() const { return killed_by_; }

private:
    pid_t pid_ = -1;
    bool reaped_ = false;
    std::optional<int> exit_code_;
    int killed_by_ = 0;
};

}  // namespace kuupvo::test
