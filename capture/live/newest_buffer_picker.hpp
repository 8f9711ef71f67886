#pragma once
// Taking the newest of the buffers a camera filled since the last look (DESIGN.md: the VO loop wants the newest
// frame, never a backlog), shared by the V4L2 and libcamera sessions: the older ones go straight back to the
// device and count as dropped, as do gaps in the driver's sequence numbers; buffers the driver flagged bad are
// skipped.
#include <cstdint>
#include <optional>

#include "capture/frame_source.hpp"

namespace kuupvo::capture {

class NewestBufferPicker {
public:
    /// Accounts one buffer taken from the device (`id`: the open device's name for it). Returns the buffer that may be
    /// handed back to the device now: this one when it is bad, else the previous newest, which it replaces.
    std::optional<std::uint64_t> offer(std::uint64_t id, std::uint32_t sequence, bool good,
                                       FrameSourceCounters& counters);
    /// The newest good buffer offered since the last call, if any; the caller hands it back after reading it.
    std::optional<std::uint64_t> take_newest();

private:
    bool have_sequence_ = false;
    std::uint32_t last_sequence_ = 0;
    std::optional<std::uint64_t> newest_;
};

}  // namespace kuupvo::capture
