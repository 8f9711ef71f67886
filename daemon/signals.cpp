#include "daemon/signals.hpp"

#include <atomic>
#include <csignal>
#include <ctime>
#include <iterator>

namespace kuupvo::daemon {

namespace {
constexpr int kDaemonSignals[] = {SIGTERM, SIGINT, SIGHUP, SIGUSR1};

// One bit per signal of kDaemonSignals that a thread outside kuupvod's own received. A lock-free atomic is all a
// signal handler may touch.
std::atomic<unsigned> recorded_signals{0};
static_assert(std::atomic<unsigned>::is_always_lock_free);

unsigned bit_of(int signal) {
    for (unsigned i = 0; i < std::size(kDaemonSignals); ++i)
        if (kDaemonSignals[i] == signal) return 1u << i;
    return 0;
}

extern "C" void record_signal(int signal) { recorded_signals.fetch_or(bit_of(signal)); }

sigset_t daemon_signals() {
    sigset_t set;
    sigemptyset(&set);
    for (int signal : kDaemonSignals) sigaddset(&set, signal);
    return set;
}

void add_request(SignalRequests& requests, int signal) {
    if (signal == SIGTERM || signal == SIGINT) {
        requests.stop = true;
        requests.stop_signal = signal;
    } else if (signal == SIGHUP) {
        requests.reload = true;
    } else if (signal == SIGUSR1) {
        requests.statistics = true;
    }
}
}  // namespace

void claim_daemon_signals() {
    const sigset_t set = daemon_signals();
    pthread_sigmask(SIG_BLOCK, &set, nullptr);
    struct sigaction action {};
    action.sa_handler = record_signal;
    sigemptyset(&action.sa_mask);
    action.sa_flags = SA_RESTART;  // a foreign thread's own system calls go on as if nothing had come
    for (int signal : kDaemonSignals) sigaction(signal, &action, nullptr);
}

SignalRequests take_pending_signals() {
    const sigset_t set = daemon_signals();
    const timespec no_wait{0, 0};
    SignalRequests requests;
    const unsigned recorded = recorded_signals.exchange(0);
    for (int signal : kDaemonSignals)
        if (recorded & bit_of(signal)) add_request(requests, signal);
    for (int signal = sigtimedwait(&set, nullptr, &no_wait); signal > 0;
         signal = sigtimedwait(&set, nullptr, &no_wait)) {
        add_request(requests, signal);
    }
    return requests;
}

}  // namespace kuupvo::daemon
