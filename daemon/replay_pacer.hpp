#pragma once
// `--pace realtime`: when each replayed frame is due on the monotonic clock, so that frames reach the ring at the
// dataset's own pace and the VO loop drops frames as it would on the rover. Time is a parameter.
#include <cstdint>
#include <optional>

#include "common/timestamp.hpp"

namespace kuupvo::daemon {

class ReplayPacer {
public:
    /// The monotonic time at which the frame stamped `capture_time` (the dataset's clock) is due, `now` being when
    /// it was read. The first frame is due at once; every later one as long after it as its stamp is after the
    /// first's. A frame read after its time is simply late (due in the past): the pacer never skips frames to
    /// catch up, as dropping is the VO loop's decision. The first gap between two frames' stamps longer than
    /// kLongGapS is warned about, as the replay then waits that long with nothing to say why.
    Timestamp due(Timestamp capture_time, Timestamp now);

    static constexpr double kLongGapS = 5.0;
    /// Gaps longer than kLongGapS so far (only the first is warned about).
    std::uint64_t long_gaps() const { return long_gaps_; }

private:
    struct Origin {
        Timestamp capture_time;  ///< the first frame's stamp
        Timestamp due;           ///< when it was due
    };
    std::optional<Origin> origin_;
    Timestamp previous_;
    std::uint64_t long_gaps_ = 0;
};

}  // namespace kuupvo::daemon
