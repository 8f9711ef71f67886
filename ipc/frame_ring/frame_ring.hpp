#pragma once
// Writer and reader of the shared-memory frame ring; the layout is in frame_ring_layout.hpp.
//
//   auto writer = FrameRingWriter::create({"/kuupvo-frames", 8, 1280 * 720}, now);   // capture thread
//   writer->write(frame, now);
//   auto reader = FrameRingReader::open("/kuupvo-frames");                           // any process
//   FrameRingReader::Read r = reader->read_newest(frame);
//
// Times are CLOCK_MONOTONIC nanoseconds passed in by the caller (DESIGN.md: time is a parameter).
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include <sys/types.h>

#include "common/frame.hpp"
#include "common/result.hpp"

namespace kuupvo::ipc {

struct FrameRingHeader;
struct FrameRingSlotHeader;

struct FrameRingOptions {
    std::string name = "/kuupvo-frames";  ///< POSIX shm name: /dev/shm/kuupvo-frames
    std::uint32_t slot_count = 8;
    std::uint64_t slot_payload_bytes = 1280 * 720;  ///< largest image a slot holds (rows * step)
    unsigned mode = 0640;                           ///< permission bits of the segment (ring_mode_problem)
    /// Group of the segment, whose members may read the frames; "" or a group that does not exist: the writer's
    /// own (effective) group.
    std::string group = "kuupvo";
    /// A writer record whose heartbeat is older than this is stale, whoever its pid is.
    std::int64_t writer_timeout_ns = 1'000'000'000;
};

/// An mmap of a shm object, unmapped (and its fd closed) on destruction.
class SharedMapping {
public:
    SharedMapping() = default;
    SharedMapping(void* address, std::size_t size, int fd, std::uint64_t inode)
        : address_(address), size_(size), fd_(fd), inode_(inode) {}
    SharedMapping(SharedMapping&& other) noexcept;
    SharedMapping& operator=(SharedMapping&& other) noexcept;
    SharedMapping(const SharedMapping&) = delete;
    SharedMapping& operator=(const SharedMapping&) = delete;
    ~SharedMapping();

    void* address() const { return address_; }
    std::size_t size() const { return size_; }
    std::uint64_t inode() const { return inode_; }

private:
    void reset();
    void* address_ = nullptr;
    std::size_t size_ = 0;
    int fd_ = -1;
    std::uint64_t inode_ = 0;
};

/// Why `name` cannot name a ring (a POSIX shm name is "/name": one leading slash, no other, at most 255 bytes);
/// empty when it can.
std::string ring_name_problem(const std::string& name);

/// Why `mode` cannot be a ring's mode (the owner reads and writes; group and others may only read, as nobody but
/// the writer may change or truncate a ring under its readers); empty when it can.
std::string ring_mode_problem(unsigned mode);
/// "0640" (three or four octal digits) as permission bits; nullopt for anything else.
std::optional<unsigned> parse_ring_mode(const std::string& text);

class FrameRingWriter {
public:
    /// Creates the ring exclusively (O_EXCL) with the options' mode and group. An existing segment is taken over
    /// only when it is this user's, carries the ring's magic and has the same version, geometry, mode and group
    /// (readers stay attached and see the generation change); this user's ring that differs is replaced (readers see
    /// replaced()). Anything else under the name (another user's object, or one without the magic) is an error
    /// naming its owner and mode, and is left in place. So is a ring whose writer is still alive: its pid runs with
    /// the recorded start time and its heartbeat is within writer_timeout_ns.
    static Result<std::unique_ptr<FrameRingWriter>> create(const FrameRingOptions& options, std::int64_t now_ns);
    /// Clears the writer record, so that the next writer need not wait for the heartbeat to age.
    ~FrameRingWriter();
    FrameRingWriter(const FrameRingWriter&) = delete;
    FrameRingWriter& operator=(const FrameRingWriter&) = delete;

    /// Copies the frame into the next slot, stamped `now_ns` as its written time. Fails (and writes nothing) when the
    /// image does not fit a slot.
    Status write(const Frame& frame, std::int64_t now_ns);
    /// A sign of life while no frame arrives (the camera is gone), so readers can tell that from a dead writer.
    void heartbeat(std::int64_t now_ns);

    std::uint64_t generation() const;
    std::uint64_t frames_written() const;
    const FrameRingOptions& options() const { return options_; }

    /// Removes the shm name; readers that have it mapped keep their mapping.
    static void unlink(const std::string& name);

private:
    FrameRingWriter(FrameRingOptions options, SharedMapping mapping);
    /// The existing segment taken over, or null when the name is free again (it was this user's outdated ring).
    static Result<std::unique_ptr<FrameRingWriter>> take_over(const FrameRingOptions& options, gid_t gid,
                                                              std::int64_t now_ns);
    static Result<std::unique_ptr<FrameRingWriter>> create_new(const FrameRingOptions& options, gid_t gid, int fd,
                                                               std::int64_t now_ns);
    FrameRingHeader& header() const;
    FrameRingSlotHeader& slot(std::uint64_t index) const;

    FrameRingOptions options_;
    SharedMapping mapping_;
    std::uint64_t frames_written_ = 0;  ///< kept here: the segment's copy is for readers, never read back
};

class FrameRingReader {
public:
    /// Maps an existing ring read-only; fails when none exists, its header is not a kuupvo ring of this version with a
    /// geometry that fits the segment, or others than its owner may write it (they could change it under a reader).
    static Result<std::unique_ptr<FrameRingReader>> open(const std::string& name);

    enum class Read {
        frame,   ///< a new frame was copied out
        no_new,  ///< nothing newer than the last frame read
        torn,    ///< the writer overwrote the slot while it was copied, or the header did not add up (not the writer's
                 ///< doing); the frame was not returned
    };

    /// Copies the newest frame if it is newer than the last one returned. `skipped` counts the frames of this
    /// generation that were written but never returned (the reader was too slow for them).
    Read read_newest(Frame& out, std::uint64_t* skipped = nullptr);
    /// Copies the oldest frame not returned yet that the ring still holds, for a reader that wants every frame (a
    /// recorder). `skipped` counts the frames of this generation that were overwritten before they could be read.
    Read read_next(Frame& out, std::uint64_t* skipped = nullptr);

    /// Whether the writer looks alive: its pid runs with the start time it recorded and its heartbeat is at most
    /// `timeout_ns` from now.
    bool writer_alive(std::int64_t now_ns, std::int64_t timeout_ns) const;
    /// Reads that returned torn: frames overwritten while copied, and headers that did not add up.
    std::uint64_t torn_reads() const { return torn_reads_; }
    /// True when a new writer replaced the segment (a new shm object under the same name) and the reader should be
    /// opened again; a restart that reuses the segment only changes generation() and is followed automatically.
    bool replaced() const;

    std::uint64_t generation() const;
    std::uint32_t slot_count() const { return slot_count_; }

private:
    FrameRingReader(std::string name, SharedMapping mapping);
    const FrameRingHeader& header() const;
    const FrameRingSlotHeader& slot(std::uint64_t index) const;
    enum class Pick { newest, next };
    Read read(Pick pick, Frame& out, std::uint64_t* skipped);

    std::string name_;
    SharedMapping mapping_;
    // The geometry as the ring was opened, checked once against the segment's size; never read from it again.
    std::uint32_t slot_count_ = 0;
    std::uint64_t slot_payload_bytes_ = 0;
    std::uint64_t slot_stride_bytes_ = 0;
    std::uint64_t torn_reads_ = 0;
    std::uint64_t seen_generation_ = 0;
    std::uint64_t next_index_ = 0;  ///< first ring index not yet returned in seen_generation_
    cv::Mat scratch_;               ///< copy target; swapped into the caller's frame once the copy is known whole
};

}  // namespace kuupvo::ipc
