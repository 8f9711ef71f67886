#include "daemon/replay_pacer.hpp"

namespace kuupvo::daemon {

Timestamp ReplayPacer::due(Timestamp capture_time, Timestamp now) {
    if (!origin_) origin_ = Origin{capture_time, now};
    return Timestamp::from_ns(origin_->due.ns + (capture_time.ns - origin_->capture_time.ns));
}

}  // namespace kuupvo::daemon
