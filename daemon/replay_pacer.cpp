#include "daemon/replay_pacer.hpp"

#include "common/log.hpp"

namespace kuupvo::daemon {

Timestamp ReplayPacer::due(Timestamp capture_time, Timestamp now) {
    if (!origin_) {
        origin_ = Origin{capture_time, now};
    } else if (seconds_between(capture_time, previous_) > kLongGapS && long_gaps_++ == 0) {
        log::warn("replay", log::str("the frame stamped ", capture_time.seconds(), " s comes ",
                                     seconds_between(capture_time, previous_),
                                     " s after the one before: --pace "
                                     "realtime waits that long (a gap in the timestamps; --pace fast does not wait)"));
    }
    previous_ = capture_time;
    return Timestamp::from_ns(origin_->due.ns + (capture_time.ns - origin_->capture_time.ns));
}

}  // namespace kuupvo::daemon
