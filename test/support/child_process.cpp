#include "test/support/child_process.hpp"

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

namespace kuupvo::test {

std::string built_program(const std::string& name) {
    const char* build = std::getenv("KUUPVO_BUILD");
    return (std::filesystem::absolute(build && *build ? build : "build") / "bin" / name).string();
}

std::string read_text(const std::string& file) {
    std::ifstream in(file, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
}

ChildProcess::ChildProcess(const std::vector<std::string>& argv, const std::string& stdout_file,
                           const std::string& stderr_file) {
    // Under user-mode emulation (tools/build/cross-arm64.sh) the built programs are another architecture's: the
    // emulator named in $KUUPVO_PROGRAM_RUNNER, with its arguments, runs them.
    std::vector<std::string> command;
    if (const char* runner = std::getenv("KUUPVO_PROGRAM_RUNNER"); runner != nullptr) {
        std::istringstream words(runner);
        for (std::string word; words >> word;) command.push_back(word);
    }
    command.insert(command.end(), argv.begin(), argv.end());
    std::vector<char*> args;
    for (const std::string& arg : command) args.push_back(const_cast<char*>(arg.c_str()));
    args.push_back(nullptr);
    pid_ = fork();
    if (pid_ == 0) {
        const int out = open(stdout_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        const int err = open(stderr_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        if (out < 0 || err < 0 || dup2(out, STDOUT_FILENO) < 0 || dup2(err, STDERR_FILENO) < 0) _exit(126);
        // The test process may block signals (kuupvod's own tests do); the program starts with none blocked.
        sigset_t none;
        sigemptyset(&none);
        sigprocmask(SIG_SETMASK, &none, nullptr);
        execv(args[0], args.data());
        _exit(127);
    }
}

ChildProcess::~ChildProcess() {
    if (pid_ > 0 && !reaped_) {
        kill(pid_, SIGKILL);
        waitpid(pid_, nullptr, 0);
    }
}

bool ChildProcess::send(int signal) const { return pid_ > 0 && !reaped_ && kill(pid_, signal) == 0; }

std::optional<int> ChildProcess::wait_exit(double timeout_s) {
    if (pid_ <= 0) return std::nullopt;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (!reaped_) {
        int status = 0;
        const pid_t done = waitpid(pid_, &status, WNOHANG);
        if (done == pid_) {
            reaped_ = true;
            if (WIFSIGNALED(status)) killed_by_ = WTERMSIG(status);
            if (WIFEXITED(status)) exit_code_ = WEXITSTATUS(status);
            break;
        }
        if (done < 0 || std::chrono::steady_clock::now() >= deadline) break;
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return exit_code_;
}

}  // namespace kuupvo::test
