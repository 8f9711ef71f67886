#pragma once
// The binary layout of the shared-memory frame ring (/dev/shm/kuupvo-frames by default). One writer (kuupvod's
// capture thread), any number of read-only readers (the VO loop, a recorder, a preview). Readers never block the
// writer: each slot carries a sequence lock, odd while the writer fills it, so a reader detects a torn copy and
// retries or skips. Every field is fixed-size and naturally aligned so other languages can map it too.
//
// A reader trusts none of it: it copies the geometry once when it maps the ring and checks every value it reads
// afterwards against that copy, so a header changed under it costs a skipped frame, never a fault. The magic and
// version mark kuupvod's own segments: a writer replaces a segment only when it is its own and carries the magic.
#include <atomic>
#include <cstdint>

namespace kuupvo::ipc {

inline constexpr std::uint64_t kFrameRingMagic = 0x4752'4f56'5055'554bULL;  // "KUUPVORG" little-endian
inline constexpr std::uint32_t kFrameRingVersion = 3;
inline constexpr std::size_t kFrameRingSourceNameSize = 64;

struct alignas(64) FrameRingHeader {
    std::uint64_t magic;
    std::uint32_t version;
    std::uint32_t slot_count;
    std::uint64_t slot_payload_bytes;           ///< largest image (rows * step) a slot holds
    std::uint64_t slot_stride_bytes;            ///< distance between slots, header included
    std::atomic<std::uint64_t> generation;      ///< bumped at every writer start
    std::atomic<std::int64_t> writer_pid;       ///< pid of the writer that last started
    std::atomic<std::int64_t> heartbeat_ns;     ///< writer's CLOCK_MONOTONIC at its last sign of life
    std::atomic<std::uint64_t> frames_written;  ///< count of frames written in this generation; newest = count - 1
    /// The writer's start time (field 22 of /proc/PID/stat, clock ticks after boot; 0 when unknown): with the pid, who
    /// the writer is, so a pid reused by another process is not taken for a live writer.
    std::atomic<std::uint64_t> writer_start_ticks;
};

struct alignas(64) FrameRingSlotHeader {
    std::atomic<std::uint64_t> lock;  ///< sequence lock: odd while being written
    std::uint64_t ring_index;         ///< which frame of this generation the slot holds
    std::uint64_t frame_sequence;     ///< Frame::sequence
    std::int64_t capture_time_ns;     ///< Frame::capture_time
    std::int64_t written_time_ns;     ///< writer's CLOCK_MONOTONIC when it wrote the slot (Frame::written_time)
    std::int32_t width;
    std::int32_t height;
    std::int32_t cv_type;                   ///< OpenCV type, CV_8UC1 or CV_8UC3
    std::int32_t step;                      ///< bytes per row
    char source[kFrameRingSourceNameSize];  ///< Frame::source, NUL-terminated, cut to fit
};

static_assert(std::atomic<std::uint64_t>::is_always_lock_free, "the ring needs lock-free 64-bit atomics");
static_assert(std::atomic<std::int64_t>::is_always_lock_free, "the ring needs lock-free 64-bit atomics");

}  // namespace kuupvo::ipc
