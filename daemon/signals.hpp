#pragma once
// kuupvod's signals: SIGTERM and SIGINT stop it cleanly, SIGHUP reloads the config, SIGUSR1 logs statistics.
//
// They are blocked in every thread of kuupvod's own (claim_daemon_signals() runs before any of them starts, and
// threads inherit the mask) and taken synchronously by the VO loop between frames, so no handler ever interrupts the
// loop, a source's read, or a half-written trajectory, and the loop acts on them in its own thread. A library may
// start threads of its own before main() (OpenBLAS's pthread build starts its pool as it is loaded, and OpenCV's
// calls into LAPACK bring it in), which do not block them: the kernel hands a signal to such a thread, where the
// default action would end the process. A handler that only records the signal runs there instead.
namespace kuupvo::daemon {

struct SignalRequests {
    bool stop = false;        ///< SIGTERM or SIGINT arrived
    int stop_signal = 0;      ///< which one
    bool reload = false;      ///< SIGHUP
    bool statistics = false;  ///< SIGUSR1
};

/// Blocks the four signals in the calling thread and records those that reach a thread that does not block them;
/// call it before starting threads.
void claim_daemon_signals();

/// Takes every pending one of the four signals without waiting.
SignalRequests take_pending_signals();

}  // namespace kuupvo::daemon
