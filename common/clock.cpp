#include "common/clock.hpp"

#include <ctime>

namespace kuupvo {

namespace {
class MonotonicClock final : public Clock {
public:
    Timestamp now() override {
        timespec ts{};
        clock_gettime(CLOCK_MONOTONIC, &ts);
        return Timestamp::from_ns(static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec);
    }
    void sleep_for(double seconds) override {
        if (seconds <= 0) return;
        timespec ts{};
        ts.tv_sec = static_cast<time_t>(seconds);
        ts.tv_nsec = static_cast<long>((seconds - static_cast<double>(ts.tv_sec)) * 1e9);
        nanosleep(&ts, nullptr);  // an early wake-up (a signal) only shortens one wait
    }
};
}  // namespace

Clock& monotonic_clock() {
    static MonotonicClock clock;
    return clock;
}

}  // namespace kuupvo
