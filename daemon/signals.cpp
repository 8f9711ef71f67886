#include "daemon/signals.hpp"

#include <csignal>
#include <ctime>
#include <initializer_list>

namespace kuupvo::daemon {

namespace {
sigset_t daemon_signals() {
    sigset_t set;
    sigemptyset(&set);
    for (int signal : {SIGTERM, SIGINT, SIGHUP, SIGUSR1}) sigaddset(&set, signal);
    return set;
}
}  // namespace

void block_daemon_signals() {
    const sigset_t set = daemon_signals();
    pthread_sigmask(SIG_BLOCK, &set, nullptr);
}

SignalRequests take_pending_signals() {
    const sigset_t set = daemon_signals();
    const timespec no_wait{0, 0};
    SignalRequests requests;
    for (int signal = sigtimedwait(&set, nullptr, &no_wait); signal > 0;
         signal = sigtimedwait(&set, nullptr, &no_wait)) {
        if (signal == SIGTERM || signal == SIGINT) {
            requests.stop = true;
            requests.stop_signal = signal;
        } else if (signal == SIGHUP) {
            requests.reload = true;
        } else if (signal == SIGUSR1) {
            requests.statistics = true;
        }
    }
    return requests;
}

}  // namespace kuupvo::daemon
