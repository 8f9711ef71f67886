#pragma once
// kuupvod's signals: SIGTERM and SIGINT stop it cleanly, SIGHUP reloads the config, SIGUSR1 logs statistics.
//
// They are blocked in every thread (block_daemon_signals() runs before any thread starts, and threads inherit the
// mask) and taken synchronously by the VO loop between frames, so no handler ever interrupts the loop, a
// source's read, or a half-written trajectory, and the loop acts on them in its own thread.
namespace kuupvo::daemon {

struct SignalRequests {
    bool stop = false;        ///< SIGTERM or SIGINT arrived
    int stop_signal = 0;      ///< which one
    bool reload = false;      ///< SIGHUP
    bool statistics = false;  ///< SIGUSR1
};

/// Blocks the four signals in the calling thread; call it before starting threads.
void block_daemon_signals();

/// Takes every pending one of the four signals without waiting.
SignalRequests take_pending_signals();

}  // namespace kuupvo::daemon
