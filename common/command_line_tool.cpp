#include "common/command_line_tool.hpp"

#include <atomic>
#include <csignal>
#include <cstdio>

namespace kuupvo {

namespace {
std::atomic<bool> g_stop_requested{false};
static_assert(std::atomic<bool>::is_always_lock_free, "a signal handler may only touch lock-free atomics");

extern "C" void request_stop(int) { g_stop_requested.store(true); }
}  // namespace

int fail(const char* program, const std::string& message, int code) {
    std::fprintf(stderr, "%s: %s\n", program, message.c_str());
    return code;
}

void stop_on_sigint_and_sigterm() {
    struct sigaction action {};
    action.sa_handler = request_stop;
    sigemptyset(&action.sa_mask);
    sigaction(SIGINT, &action, nullptr);
    sigaction(SIGTERM, &action, nullptr);
}

bool stop_requested() { return g_stop_requested.load(); }

}  // namespace kuupvo
