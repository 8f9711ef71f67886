#pragma once
// A frame ring name of this test process (/kuupvo-test-PID-TAG), so tests never meet a running kuupvod's ring or
// each other's; the shm object is removed before and after.
#include <string>

#include <unistd.h>

#include "ipc/frame_ring/frame_ring.hpp"

namespace kuupvo::test {

struct RingName {
    std::string name;
    explicit RingName(const char* tag) : name("/kuupvo-test-" + std::to_string(getpid()) + "-" + tag) {
        ipc::FrameRingWriter::unlink(name);
    }
    ~RingName() { ipc::FrameRingWriter::unlink(name); }
    RingName(const RingName&) = delete;
    RingName& operator=(const RingName&) = delete;
    /// Whether the shm object exists.
    bool exists() const;
};

}  // namespace kuupvo::test
