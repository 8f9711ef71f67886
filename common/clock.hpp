#pragma once
// The one clock interface (DESIGN.md: time is a parameter). Everything that reads the time or waits takes a Clock&:
// vo's stage times, the daemon's loop and capture thread, the live sources' retry backoff. The process uses
// monotonic_clock() (CLOCK_MONOTONIC, the clock of live frames); tests drive a FakeClock.
#include <cmath>
#include <cstdint>

#include "common/timestamp.hpp"

namespace kuupvo {

class Clock {
public:
    virtual ~Clock() = default;
    virtual Timestamp now() = 0;
    /// Waits `seconds` (nothing when <= 0); a signal may end the wait early.
    virtual void sleep_for(double seconds) = 0;
};

/// CLOCK_MONOTONIC and nanosleep; one instance for the process, safe to use from any thread.
Clock& monotonic_clock();

/// Time that moves only when told to: a sleep advances it by the time asked for.
class FakeClock final : public Clock {
public:
    explicit FakeClock(Timestamp start = {}) : now_(start) {}
    Timestamp now() override { return now_; }
    void sleep_for(double seconds) override {
        if (seconds > 0) advance_ns(std::llround(seconds * 1e9));
    }
    void advance_ns(std::int64_t ns) { now_.ns += ns; }
    void set(Timestamp t) { now_ = t; }

private:
    Timestamp now_;
};

}  // namespace kuupvo
