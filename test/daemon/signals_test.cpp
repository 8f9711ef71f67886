#include <doctest/doctest.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <thread>

#include <unistd.h>

#include "daemon/signals.hpp"

namespace {

constexpr int kSignals[] = {SIGTERM, SIGINT, SIGHUP, SIGUSR1};

/// The test process's signal mask and actions, put back when the test ends.
class SavedSignals {
public:
    SavedSignals() {
        pthread_sigmask(SIG_SETMASK, nullptr, &mask_);
        for (std::size_t i = 0; i < std::size(kSignals); ++i) sigaction(kSignals[i], nullptr, &actions_[i]);
    }
    ~SavedSignals() {
        for (std::size_t i = 0; i < std::size(kSignals); ++i) sigaction(kSignals[i], &actions_[i], nullptr);
        pthread_sigmask(SIG_SETMASK, &mask_, nullptr);
    }

private:
    sigset_t mask_;
    struct sigaction actions_[std::size(kSignals)];
};

}  // namespace

TEST_CASE("daemon signals: blocked, then taken between frames as requests") {
    const SavedSignals saved;
    kuupvo::daemon::claim_daemon_signals();

    CHECK_FALSE(kuupvo::daemon::take_pending_signals().stop);
    raise(SIGHUP);
    raise(SIGUSR1);
    auto requests = kuupvo::daemon::take_pending_signals();
    CHECK(requests.reload);
    CHECK(requests.statistics);
    CHECK_FALSE(requests.stop);

    raise(SIGTERM);  // blocked: pending, not fatal
    requests = kuupvo::daemon::take_pending_signals();
    CHECK(requests.stop);
    CHECK(requests.stop_signal == SIGTERM);
    CHECK_FALSE(requests.reload);
    raise(SIGINT);
    CHECK(kuupvo::daemon::take_pending_signals().stop_signal == SIGINT);
    CHECK_FALSE(kuupvo::daemon::take_pending_signals().stop);  // each signal is taken once
}

// As OpenBLAS's thread pool, started while its library loads, before main(): that thread does not block the signals,
// so the kernel hands it a signal sent to the process. Before the handler, SIGHUP or SIGUSR1 ended kuupvod there.
TEST_CASE("daemon signals: a signal that reaches a thread started before them is recorded, not fatal") {
    const SavedSignals saved;
    std::atomic<bool> done{false};
    std::thread foreign([&done] {
        while (!done) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    });
    kuupvo::daemon::claim_daemon_signals();

    for (const int signal : {SIGUSR1, SIGHUP, SIGTERM}) {
        REQUIRE(kill(getpid(), signal) == 0);
        kuupvo::daemon::SignalRequests requests;
        // Delivery to the other thread is asynchronous: wait for it, up to 10 s.
        for (int waited = 0; waited < 10000; ++waited) {
            requests = kuupvo::daemon::take_pending_signals();
            if (requests.statistics || requests.reload || requests.stop) break;
            std::this_thread::sleep_for(std::chrono::milliseconds(1));
        }
        CHECK(requests.statistics == (signal == SIGUSR1));
        CHECK(requests.reload == (signal == SIGHUP));
        CHECK(requests.stop == (signal == SIGTERM));
        if (signal == SIGTERM) CHECK(requests.stop_signal == SIGTERM);
    }
    done = true;
    foreign.join();
}
