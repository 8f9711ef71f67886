#include "ipc/frame_ring/frame_ring.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <new>

#include <fcntl.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include "ipc/frame_ring/frame_ring_layout.hpp"

namespace kuupvo::ipc {
namespace {

constexpr std::uint64_t round_up(std::uint64_t n, std::uint64_t to) { return (n + to - 1) / to * to; }

std::uint64_t slot_stride(std::uint64_t payload) { return round_up(sizeof(FrameRingSlotHeader) + payload, 64); }

std::uint64_t total_size(std::uint32_t slots, std::uint64_t payload) {
    return sizeof(FrameRingHeader) + slots * slot_stride(payload);
}

std::string errno_text() { return std::strerror(errno); }

Result<SharedMapping> map_fd(int fd, int prot, const std::string& name) {
    struct stat st {};
    if (fstat(fd, &st) != 0) {
        const std::string why = errno_text();
        ::close(fd);
        return make_error("frame ring " + name + ": fstat: " + why);
    }
    const auto size = static_cast<std::size_t>(st.st_size);
    if (size < sizeof(FrameRingHeader)) {
        ::close(fd);
        return make_error("frame ring " + name + ": too small to be a frame ring (" + std::to_string(size) + " bytes)");
    }
    void* address = mmap(nullptr, size, prot, MAP_SHARED, fd, 0);
    if (address == MAP_FAILED) {
        const std::string why = errno_text();
        ::close(fd);
        return make_error("frame ring " + name + ": mmap: " + why);
    }
    return SharedMapping(address, size, fd, static_cast<std::uint64_t>(st.st_ino));
}

bool geometry_matches(const FrameRingHeader& h, const FrameRingOptions& o, std::size_t mapped) {
    return h.magic == kFrameRingMagic && h.version == kFrameRingVersion && h.slot_count == o.slot_count &&
           h.slot_payload_bytes == o.slot_payload_bytes && h.slot_stride_bytes == slot_stride(o.slot_payload_bytes) &&
           mapped == total_size(o.slot_count, o.slot_payload_bytes);
}

}  // namespace

std::string ring_name_problem(const std::string& name) {
    if (name.size() < 2 || name[0] != '/' || name.find('/', 1) != std::string::npos)
        return "must look like /name (one leading slash, no other)";
    if (name.size() > 255) return "is longer than 255 bytes";
    return "";
}

// --- SharedMapping ---------------------------------------------------------------------------------------------

SharedMapping::SharedMapping(SharedMapping&& other) noexcept { *this = std::move(other); }

SharedMapping& SharedMapping::operator=(SharedMapping&& other) noexcept {
    if (this != &other) {
        reset();
        std::swap(address_, other.address_);
        std::swap(size_, other.size_);
        std::swap(fd_, other.fd_);
        std::swap(inode_, other.inode_);
    }
    return *this;
}

SharedMapping::~SharedMapping() { reset(); }

void SharedMapping::reset() {
    if (address_) munmap(address_, size_);
    if (fd_ >= 0) ::close(fd_);
    address_ = nullptr;
    size_ = 0;
    fd_ = -1;
}

// --- Writer ----------------------------------------------------------------------------------------------------

FrameRingWriter::FrameRingWriter(FrameRingOptions options, SharedMapping mapping)
    : options_(std::move(options)), mapping_(std::move(mapping)) {}

FrameRingHeader& FrameRingWriter::header() const { return *static_cast<FrameRingHeader*>(mapping_.address()); }

FrameRingSlotHeader& FrameRingWriter::slot(std::uint64_t index) const {
    auto* base = static_cast<char*>(mapping_.address()) + sizeof(FrameRingHeader);
    return *reinterpret_cast<FrameRingSlotHeader*>(base + (index % options_.slot_count) *
                                                              slot_stride(options_.slot_payload_bytes));
}

Result<std::unique_ptr<FrameRingWriter>> FrameRingWriter::create(const FrameRingOptions& options, std::int64_t now_ns) {
    if (const std::string problem = ring_name_problem(options.name); !problem.empty())
        return make_error("frame ring name '" + options.name + "' " + problem);
    if (options.slot_count < 2) return make_error("frame ring " + options.name + ": needs at least 2 slots");
    if (options.slot_payload_bytes == 0) return make_error("frame ring " + options.name + ": slot size is 0");

    // Take over a ring of the same geometry so that attached readers follow the restart by its generation.
    if (int fd = shm_open(options.name.c_str(), O_RDWR, 0); fd >= 0) {
        auto mapping = map_fd(fd, PROT_READ | PROT_WRITE, options.name);
        if (mapping && geometry_matches(*static_cast<FrameRingHeader*>(mapping->address()), options, mapping->size())) {
            std::unique_ptr<FrameRingWriter> writer(new FrameRingWriter(options, std::move(*mapping)));
            FrameRingHeader& h = writer->header();
            h.writer_pid.store(getpid(), std::memory_order_relaxed);
            h.heartbeat_ns.store(now_ns, std::memory_order_relaxed);
            h.frames_written.store(0, std::memory_order_relaxed);
            h.generation.fetch_add(1, std::memory_order_release);
            return writer;
        }
        shm_unlink(options.name.c_str());  // another geometry or garbage: replace it; old readers see replaced()
    }

    const int fd = shm_open(options.name.c_str(), O_RDWR | O_CREAT | O_EXCL, 0644);
    if (fd < 0) return make_error("frame ring " + options.name + ": shm_open: " + errno_text());
    const std::uint64_t size = total_size(options.slot_count, options.slot_payload_bytes);
    if (ftruncate(fd, static_cast<off_t>(size)) != 0) {
        const std::string why = errno_text();
        ::close(fd);
        shm_unlink(options.name.c_str());
        return make_error("frame ring " + options.name + ": cannot size it to " + std::to_string(size) +
                          " bytes: " + why);
    }
    auto mapping = map_fd(fd, PROT_READ | PROT_WRITE, options.name);
    if (!mapping) return mapping.error();
    // The zero-filled object becomes a header and slots; the magic goes in last so a reader never accepts a
    // half-made ring.
    auto* h = new (mapping->address()) FrameRingHeader{};
    h->version = kFrameRingVersion;
    h->slot_count = options.slot_count;
    h->slot_payload_bytes = options.slot_payload_bytes;
    h->slot_stride_bytes = slot_stride(options.slot_payload_bytes);
    h->writer_pid.store(getpid(), std::memory_order_relaxed);
    h->heartbeat_ns.store(now_ns, std::memory_order_relaxed);
    std::unique_ptr<FrameRingWriter> writer(new FrameRingWriter(options, std::move(*mapping)));
    for (std::uint32_t i = 0; i < options.slot_count; ++i) new (&writer->slot(i)) FrameRingSlotHeader{};
    h->generation.store(1, std::memory_order_relaxed);
    std::atomic_thread_fence(std::memory_order_release);
    h->magic = kFrameRingMagic;
    return writer;
}

Status FrameRingWriter::write(const Frame& frame, std::int64_t now_ns) {
    const cv::Mat& image = frame.image;
    if (image.empty()) return make_error("frame ring: empty image");
    if (image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3))
        return make_error("frame ring: only 8-bit grey or BGR images are carried");
    const std::uint64_t row_bytes = static_cast<std::uint64_t>(image.cols) * image.elemSize();
    if (row_bytes * static_cast<std::uint64_t>(image.rows) > options_.slot_payload_bytes) {
        return make_error("frame ring: a " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                          " image does not fit a slot of " + std::to_string(options_.slot_payload_bytes) + " bytes");
    }
    FrameRingHeader& h = header();
    const std::uint64_t index = h.frames_written.load(std::memory_order_relaxed);
    FrameRingSlotHeader& s = slot(index);

    const std::uint64_t lock = s.lock.load(std::memory_order_relaxed);
    s.lock.store(lock + 1, std::memory_order_relaxed);  // odd: being written
    std::atomic_thread_fence(std::memory_order_release);
    s.ring_index = index;
    s.frame_sequence = frame.sequence;
    s.capture_time_ns = frame.capture_time.ns;
    s.written_time_ns = now_ns;
    s.width = image.cols;
    s.height = image.rows;
    s.cv_type = image.type();
    s.step = static_cast<std::int32_t>(row_bytes);
    std::memset(s.source, 0, sizeof s.source);
    std::memcpy(s.source, frame.source.data(), std::min(frame.source.size(), sizeof s.source - 1));
    auto* payload = reinterpret_cast<unsigned char*>(&s + 1);
    for (int r = 0; r < image.rows; ++r) std::memcpy(payload + r * row_bytes, image.ptr(r), row_bytes);
    s.lock.store(lock + 2, std::memory_order_release);

    h.frames_written.store(index + 1, std::memory_order_release);
    h.heartbeat_ns.store(now_ns, std::memory_order_release);
    return {};
}

void FrameRingWriter::heartbeat(std::int64_t now_ns) { header().heartbeat_ns.store(now_ns, std::memory_order_release); }

std::uint64_t FrameRingWriter::generation() const { return header().generation.load(std::memory_order_acquire); }

std::uint64_t FrameRingWriter::frames_written() const {
    return header().frames_written.load(std::memory_order_acquire);
}

void FrameRingWriter::unlink(const std::string& name) { shm_unlink(name.c_str()); }

// --- Reader ----------------------------------------------------------------------------------------------------

FrameRingReader::FrameRingReader(std::string name, SharedMapping mapping)
    : name_(std::move(name)), mapping_(std::move(mapping)) {}

const FrameRingHeader& FrameRingReader::header() const {
    return *static_cast<const FrameRingHeader*>(mapping_.address());
}

const FrameRingSlotHeader& FrameRingReader::slot(std::uint64_t index) const {
    const FrameRingHeader& h = header();
    const auto* base = static_cast<const char*>(mapping_.address()) + sizeof(FrameRingHeader);
    return *reinterpret_cast<const FrameRingSlotHeader*>(base + (index % h.slot_count) * h.slot_stride_bytes);
}

Result<std::unique_ptr<FrameRingReader>> FrameRingReader::open(const std::string& name) {
    const int fd = shm_open(name.c_str(), O_RDONLY, 0);
    if (fd < 0) return make_error("frame ring " + name + ": cannot open (is kuupvod running?): " + errno_text());
    auto mapping = map_fd(fd, PROT_READ, name);
    if (!mapping) return mapping.error();
    const auto& h = *static_cast<const FrameRingHeader*>(mapping->address());
    if (h.magic != kFrameRingMagic) return make_error("frame ring " + name + ": not a kuupvo frame ring (bad magic)");
    std::atomic_thread_fence(std::memory_order_acquire);
    if (h.version != kFrameRingVersion) {
        return make_error("frame ring " + name + ": layout version " + std::to_string(h.version) +
                          ", this reader understands " + std::to_string(kFrameRingVersion));
    }
    if (h.slot_count == 0 || mapping->size() < sizeof(FrameRingHeader) + h.slot_count * h.slot_stride_bytes ||
        h.slot_stride_bytes < sizeof(FrameRingSlotHeader) + h.slot_payload_bytes)
        return make_error("frame ring " + name + ": header does not match its size");
    return std::unique_ptr<FrameRingReader>(new FrameRingReader(name, std::move(*mapping)));
}

FrameRingReader::Read FrameRingReader::read_newest(Frame& out, std::uint64_t* skipped) {
    return read(Pick::newest, out, skipped);
}

FrameRingReader::Read FrameRingReader::read_next(Frame& out, std::uint64_t* skipped) {
    return read(Pick::next, out, skipped);
}

FrameRingReader::Read FrameRingReader::read(Pick pick, Frame& out, std::uint64_t* skipped) {
    const FrameRingHeader& h = header();
    constexpr int kAttempts = 3;
    for (int attempt = 0; attempt < kAttempts; ++attempt) {
        const std::uint64_t generation = h.generation.load(std::memory_order_acquire);
        if (generation != seen_generation_) {
            seen_generation_ = generation;
            next_index_ = 0;
        }
        const std::uint64_t written = h.frames_written.load(std::memory_order_acquire);
        if (written <= next_index_) return Read::no_new;
        // The slot after the newest is the one the writer fills next, so the oldest safe one is slot_count - 1 back.
        const std::uint64_t oldest_held = written > h.slot_count - 1 ? written - (h.slot_count - 1) : 0;
        const std::uint64_t index = pick == Pick::newest ? written - 1 : std::max(next_index_, oldest_held);
        const FrameRingSlotHeader& s = slot(index);

        const std::uint64_t lock_before = s.lock.load(std::memory_order_acquire);
        if (lock_before & 1U) continue;
        const std::uint64_t ring_index = s.ring_index;
        const int width = s.width, height = s.height, type = s.cv_type, step = s.step;
        const std::uint64_t sequence = s.frame_sequence;
        const std::int64_t capture_ns = s.capture_time_ns;
        const std::int64_t written_ns = s.written_time_ns;
        char source[kFrameRingSourceNameSize];
        std::memcpy(source, s.source, sizeof source);
        const bool plausible =
            ring_index == index && width > 0 && height > 0 && step > 0 &&
            static_cast<std::uint64_t>(step) * static_cast<std::uint64_t>(height) <= h.slot_payload_bytes &&
            (type == CV_8UC1 || type == CV_8UC3) &&
            static_cast<std::uint64_t>(width) * CV_ELEM_SIZE(type) == static_cast<std::uint64_t>(step);
        if (!plausible) continue;
        scratch_.create(height, width, type);
        std::memcpy(scratch_.data, reinterpret_cast<const unsigned char*>(&s + 1),
                    static_cast<std::size_t>(step) * static_cast<std::size_t>(height));
        std::atomic_thread_fence(std::memory_order_acquire);
        if (s.lock.load(std::memory_order_relaxed) != lock_before) continue;
        if (h.generation.load(std::memory_order_relaxed) != generation) continue;

        if (skipped) *skipped = index - next_index_;
        next_index_ = index + 1;
        cv::swap(out.image, scratch_);
        out.sequence = sequence;
        out.capture_time = Timestamp{capture_ns};
        out.written_time = Timestamp{written_ns};
        source[kFrameRingSourceNameSize - 1] = '\0';
        out.source = source;
        return Read::frame;
    }
    return Read::torn;
}

bool FrameRingReader::writer_alive(std::int64_t now_ns, std::int64_t timeout_ns) const {
    const FrameRingHeader& h = header();
    const auto pid = static_cast<pid_t>(h.writer_pid.load(std::memory_order_acquire));
    const bool process_exists = pid > 0 && (kill(pid, 0) == 0 || errno == EPERM);
    return process_exists && now_ns - h.heartbeat_ns.load(std::memory_order_acquire) <= timeout_ns;
}

bool FrameRingReader::replaced() const {
    const int fd = shm_open(name_.c_str(), O_RDONLY, 0);
    if (fd < 0) return true;
    struct stat st {};
    const bool same = fstat(fd, &st) == 0 && static_cast<std::uint64_t>(st.st_ino) == mapping_.inode();
    ::close(fd);
    return !same;
}

std::uint64_t FrameRingReader::generation() const { return header().generation.load(std::memory_order_acquire); }

std::uint32_t FrameRingReader::slot_count() const { return header().slot_count; }

}  // namespace kuupvo::ipc
