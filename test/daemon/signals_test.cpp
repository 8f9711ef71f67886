#include <doctest/doctest.h>

#include <csignal>

#include "daemon/signals.hpp"

TEST_CASE("daemon signals: blocked, then taken between frames as requests") {
    sigset_t previous;
    pthread_sigmask(SIG_SETMASK, nullptr, &previous);
    kuupvo::daemon::block_daemon_signals();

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

    pthread_sigmask(SIG_SETMASK, &previous, nullptr);
}
