#include "ipc/frame_ring/frame_ring.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <new>
#include <vector>

#include <fcntl.h>
#include <grp.h>
#include <pwd.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include "common/log.hpp"
#include "ipc/frame_ring/frame_ring_layout.hpp"

namespace kuupvo::ipc {
namespace {

constexpr const char* kLog = "frame_ring";

constexpr std::uint64_t round_up(std::uint64_t n, std::uint64_t to) { return (n + to - 1) / to * to; }

std::uint64_t slot_stride(std::uint64_t payload) { return round_up(sizeof(FrameRingSlotHeader) + payload, 64); }

std::uint64_t total_size(std::uint32_t slots, std::uint64_t payload) {
    return sizeof(FrameRingHeader) + slots * slot_stride(payload);
}

std::string errno_text() { return std::strerror(errno); }

std::string octal(unsigned mode) {
    char text[8];
    std::snprintf(text, sizeof text, "%04o", mode & 07777U);
    return text;
}

std::string user_text(uid_t uid) {
    std::string text = "uid " + std::to_string(uid);
    std::vector<char> buffer(4096);
    passwd entry{};
    passwd* found = nullptr;
    if (getpwuid_r(uid, &entry, buffer.data(), buffer.size(), &found) == 0 && found)
        text += std::string(" (") + found->pw_name + ")";
    return text;
}

/// Glibc keeps POSIX shared memory in /dev/shm; only for naming an object this process may not open.
std::string shm_path(const std::string& name) { return "/dev/shm" + name; }

/// The gid the ring gets: the named group's, or this process's own when the name is empty or no such group exists.
gid_t ring_group(const std::string& name, const std::string& ring) {
    if (name.empty()) return getegid();
    std::vector<char> buffer(16384);
    group entry{};
    group* found = nullptr;
    if (getgrnam_r(name.c_str(), &entry, buffer.data(), buffer.size(), &found) == 0 && found) return found->gr_gid;
    log::info(kLog, "frame ring " + ring + ": there is no group " + name + "; the ring keeps this process's group (" +
                        std::to_string(getegid()) + "), and only its members and the owner may read it");
    return getegid();
}

/// Field 22 of /proc/PID/stat, the process's start in clock ticks after boot; nullopt when the entry cannot be read
/// (no such process, no /proc, or hidden by hidepid).
std::optional<std::uint64_t> process_start_ticks(std::int64_t pid) {
    const std::string path = "/proc/" + std::to_string(pid) + "/stat";
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return std::nullopt;
    char text[1024];
    const ssize_t got = ::read(fd, text, sizeof text - 1);
    ::close(fd);
    if (got <= 0) return std::nullopt;
    text[got] = '\0';
    // The command name (field 2) is in parentheses and may hold anything, ')' and spaces too: count from the last ')'.
    const char* field = std::strrchr(text, ')');
    if (!field) return std::nullopt;
    for (int n = 2; n < 22; ++n) {
        field = std::strchr(field + 1, ' ');
        if (!field) return std::nullopt;
    }
    char* end = nullptr;
    const unsigned long long ticks = std::strtoull(field + 1, &end, 10);
    if (end == field + 1) return std::nullopt;
    return ticks;
}

bool within(std::int64_t a, std::int64_t b, std::int64_t tolerance) {
    // |a - b| in unsigned arithmetic, which cannot overflow however far apart the two are.
    const std::uint64_t distance = a >= b ? static_cast<std::uint64_t>(a) - static_cast<std::uint64_t>(b)
                                          : static_cast<std::uint64_t>(b) - static_cast<std::uint64_t>(a);
    return tolerance >= 0 && distance <= static_cast<std::uint64_t>(tolerance);
}

/// A writer record is alive while its heartbeat is recent and its pid is the process that wrote it: same start
/// time. A record without a start time counts only where the pid's start cannot be read at all.
bool writer_record_alive(const FrameRingHeader& h, bool has_start_ticks, std::int64_t now_ns, std::int64_t timeout_ns) {
    const std::int64_t pid = h.writer_pid.load(std::memory_order_acquire);
    if (pid <= 0 || pid > std::numeric_limits<pid_t>::max()) return false;
    if (!within(now_ns, h.heartbeat_ns.load(std::memory_order_acquire), timeout_ns)) return false;
    const std::uint64_t recorded = has_start_ticks ? h.writer_start_ticks.load(std::memory_order_acquire) : 0;
    if (const auto start = process_start_ticks(pid)) return recorded != 0 && *start == recorded;
    return kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM;
}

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
    return h.version == kFrameRingVersion && h.slot_count == o.slot_count &&
           h.slot_payload_bytes == o.slot_payload_bytes && h.slot_stride_bytes == slot_stride(o.slot_payload_bytes) &&
           mapped == total_size(o.slot_count, o.slot_payload_bytes);
}

Error foreign_object(const std::string& name, const struct stat& st, const std::string& what) {
    return make_error("frame ring " + name + ": " + shm_path(name) + " " + what + " (owner " + user_text(st.st_uid) +
                      ", mode " + octal(st.st_mode) + "; this process runs as " + user_text(geteuid()) +
                      "): it is not this kuupvod's ring and is left in place; remove it, or set another "
                      "frame_ring.name");
}

}  // namespace

std::string ring_name_problem(const std::string& name) {
    if (name.size() < 2 || name[0] != '/' || name.find('/', 1) != std::string::npos)
        return "must look like /name (one leading slash, no other)";
    if (name.size() > 255) return "is longer than 255 bytes";
    return "";
}

std::string ring_mode_problem(unsigned mode) {
    if ((mode & 0600U) != 0600U) return "must let the owner read and write (0600)";
    if ((mode & ~0644U) != 0) return "may give group and others read only (bits within 0644)";
    return "";
}

std::optional<unsigned> parse_ring_mode(const std::string& text) {
    if (text.size() < 3 || text.size() > 4) return std::nullopt;
    unsigned mode = 0;
    for (const char c : text) {
        if (c < '0' || c > '7') return std::nullopt;
        mode = mode * 8 + static_cast<unsigned>(c - '0');
    }
    return mode;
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

FrameRingWriter::~FrameRingWriter() {
    if (mapping_.address()) header().writer_pid.store(0, std::memory_order_release);
}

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
    if (const std::string problem = ring_mode_problem(options.mode); !problem.empty())
        return make_error("frame ring " + options.name + ": mode " + octal(options.mode) + " " + problem);
    const gid_t gid = ring_group(options.group, options.name);

    // Two rounds: the second follows the removal of this user's outdated ring.
    for (int round = 0; round < 2; ++round) {
        const int fd = shm_open(options.name.c_str(), O_RDWR | O_CREAT | O_EXCL, 0600);
        if (fd >= 0) return create_new(options, gid, fd, now_ns);
        if (errno != EEXIST) return make_error("frame ring " + options.name + ": shm_open: " + errno_text());
        auto existing = take_over(options, gid, now_ns);
        if (!existing || *existing) return existing;
    }
    return make_error("frame ring " + options.name +
                      ": the name came back after it was removed (another process "
                      "keeps creating it)");
}

Result<std::unique_ptr<FrameRingWriter>> FrameRingWriter::take_over(const FrameRingOptions& options, gid_t gid,
                                                                    std::int64_t now_ns) {
    const std::string& name = options.name;
    const int fd = shm_open(name.c_str(), O_RDWR, 0);
    if (fd < 0) {
        if (errno == ENOENT) return std::unique_ptr<FrameRingWriter>();  // gone meanwhile: create it
        const std::string why = errno_text();
        struct stat st {};
        if (::stat(shm_path(name).c_str(), &st) == 0) return foreign_object(name, st, "cannot be opened (" + why + ")");
        return make_error("frame ring " + name + ": exists but cannot be opened: " + why);
    }
    struct stat st {};
    if (fstat(fd, &st) != 0) {
        const std::string why = errno_text();
        ::close(fd);
        return make_error("frame ring " + name + ": fstat: " + why);
    }
    if (st.st_uid != geteuid()) {
        ::close(fd);
        return foreign_object(name, st, "belongs to another user");
    }
    if (static_cast<std::size_t>(st.st_size) < sizeof(FrameRingHeader)) {
        ::close(fd);
        return foreign_object(name, st, "is not a kuupvo frame ring (too small for its header)");
    }
    auto mapping = map_fd(fd, PROT_READ | PROT_WRITE, name);
    if (!mapping) return mapping.error();
    auto& h = *static_cast<FrameRingHeader*>(mapping->address());
    if (h.magic != kFrameRingMagic) return foreign_object(name, st, "is not a kuupvo frame ring (no ring magic)");
    // The header fields up to frames_written sit where every version of the layout had them.
    const bool same_version = h.version == kFrameRingVersion;
    if (writer_record_alive(h, same_version, now_ns, options.writer_timeout_ns)) {
        return make_error("frame ring " + name + " is being written by another running process (pid " +
                          std::to_string(h.writer_pid.load()) +
                          ", another kuupvod?): stop it, or give this one a frame_ring.name of its own");
    }
    const bool same_kind =
        geometry_matches(h, options, mapping->size()) && (st.st_mode & 07777U) == options.mode && st.st_gid == gid;
    if (!same_kind) {
        // Only this user's own ring gets here, so the unlink removes nothing of anyone else's; its readers keep
        // their mapping and see replaced().
        log::info(kLog, "frame ring " + name + ": replacing this user's ring of another geometry, version, mode (" +
                            octal(st.st_mode) + ") or group");
        shm_unlink(name.c_str());
        return std::unique_ptr<FrameRingWriter>();
    }
    // Take over a ring of the same kind so that attached readers follow the restart by its generation.
    std::unique_ptr<FrameRingWriter> writer(new FrameRingWriter(options, std::move(*mapping)));
    h.writer_pid.store(getpid(), std::memory_order_relaxed);
    h.writer_start_ticks.store(process_start_ticks(getpid()).value_or(0), std::memory_order_relaxed);
    h.heartbeat_ns.store(now_ns, std::memory_order_relaxed);
    h.frames_written.store(0, std::memory_order_relaxed);
    h.generation.fetch_add(1, std::memory_order_release);
    return writer;
}

Result<std::unique_ptr<FrameRingWriter>> FrameRingWriter::create_new(const FrameRingOptions& options, gid_t gid, int fd,
                                                                     std::int64_t now_ns) {
    const std::string& name = options.name;
    const std::uint64_t size = total_size(options.slot_count, options.slot_payload_bytes);
    // The group first, then the mode: the object was created 0600, and widens only once its group is right. The
    // mode is set explicitly, whatever the umask. Reserving the memory now turns a full /dev/shm into this error
    // instead of a SIGBUS at the first frame.
    std::string failed;
    if (gid != getegid() && fchown(fd, static_cast<uid_t>(-1), gid) != 0) {
        failed = "cannot give it to group " + options.group + " (" + errno_text() +
                 "): kuupvod's user must be a member, or set frame_ring.group to \"\"";
    } else if (fchmod(fd, options.mode) != 0) {
        failed = "fchmod " + octal(options.mode) + ": " + errno_text();
    } else if (const int error = posix_fallocate(fd, 0, static_cast<off_t>(size)); error != 0) {
        failed = "cannot reserve " + std::to_string(size) + " bytes: " + std::strerror(error);
    }
    if (!failed.empty()) {
        ::close(fd);
        shm_unlink(name.c_str());  // created above by this call (O_EXCL): nobody else's
        return make_error("frame ring " + name + ": " + failed);
    }
    auto mapping = map_fd(fd, PROT_READ | PROT_WRITE, name);
    if (!mapping) {
        shm_unlink(name.c_str());
        return mapping.error();
    }
    // The zero-filled object becomes a header and slots; the magic goes in last so a reader never accepts a
    // half-made ring.
    auto* h = new (mapping->address()) FrameRingHeader{};
    h->version = kFrameRingVersion;
    h->slot_count = options.slot_count;
    h->slot_payload_bytes = options.slot_payload_bytes;
    h->slot_stride_bytes = slot_stride(options.slot_payload_bytes);
    h->writer_pid.store(getpid(), std::memory_order_relaxed);
    h->writer_start_ticks.store(process_start_ticks(getpid()).value_or(0), std::memory_order_relaxed);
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
    const std::uint64_t index = frames_written_;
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

    frames_written_ = index + 1;
    h.frames_written.store(frames_written_, std::memory_order_release);
    h.heartbeat_ns.store(now_ns, std::memory_order_release);
    return {};
}

void FrameRingWriter::heartbeat(std::int64_t now_ns) { header().heartbeat_ns.store(now_ns, std::memory_order_release); }

std::uint64_t FrameRingWriter::generation() const { return header().generation.load(std::memory_order_acquire); }

std::uint64_t FrameRingWriter::frames_written() const { return frames_written_; }

void FrameRingWriter::unlink(const std::string& name) { shm_unlink(name.c_str()); }

// --- Reader ----------------------------------------------------------------------------------------------------

FrameRingReader::FrameRingReader(std::string name, SharedMapping mapping)
    : name_(std::move(name)), mapping_(std::move(mapping)) {
    const FrameRingHeader& h = header();
    slot_count_ = h.slot_count;
    slot_payload_bytes_ = h.slot_payload_bytes;
    slot_stride_bytes_ = h.slot_stride_bytes;
}

const FrameRingHeader& FrameRingReader::header() const {
    return *static_cast<const FrameRingHeader*>(mapping_.address());
}

const FrameRingSlotHeader& FrameRingReader::slot(std::uint64_t index) const {
    const auto* base = static_cast<const char*>(mapping_.address()) + sizeof(FrameRingHeader);
    return *reinterpret_cast<const FrameRingSlotHeader*>(base + (index % slot_count_) * slot_stride_bytes_);
}

Result<std::unique_ptr<FrameRingReader>> FrameRingReader::open(const std::string& name) {
    const int fd = shm_open(name.c_str(), O_RDONLY, 0);
    if (fd < 0) return make_error("frame ring " + name + ": cannot open (is kuupvod running?): " + errno_text());
    struct stat st {};
    if (fstat(fd, &st) == 0 && (st.st_mode & 0022U) != 0) {
        ::close(fd);
        return make_error("frame ring " + name + ": others than its owner may write it (mode " + octal(st.st_mode) +
                          ", owner " + user_text(st.st_uid) + "), so it could change under the reader: not read");
    }
    auto mapping = map_fd(fd, PROT_READ, name);
    if (!mapping) return mapping.error();
    const auto& h = *static_cast<const FrameRingHeader*>(mapping->address());
    if (h.magic != kFrameRingMagic) return make_error("frame ring " + name + ": not a kuupvo frame ring (bad magic)");
    std::atomic_thread_fence(std::memory_order_acquire);
    if (h.version != kFrameRingVersion) {
        return make_error("frame ring " + name + ": layout version " + std::to_string(h.version) +
                          ", this reader understands " + std::to_string(kFrameRingVersion));
    }
    // Each bound divides rather than multiplies, so no header value can overflow its way past a check.
    const std::uint64_t slots_bytes = mapping->size() - sizeof(FrameRingHeader);
    const std::uint64_t stride = h.slot_stride_bytes;
    const bool fits =
        h.slot_count > 0 && stride >= sizeof(FrameRingSlotHeader) && stride % alignof(FrameRingSlotHeader) == 0 &&
        h.slot_payload_bytes <= stride - sizeof(FrameRingSlotHeader) && h.slot_count <= slots_bytes / stride;
    if (!fits) {
        return make_error("frame ring " + name + ": header does not match its size (" + std::to_string(h.slot_count) +
                          " slots of " + std::to_string(stride) + " bytes in " + std::to_string(mapping->size()) + ")");
    }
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
        if (written < next_index_) {
            // The count went back within a generation, which its writer never does: follow it from here, or a
            // count set near 2^64 would hide every later frame.
            next_index_ = written;
            break;
        }
        if (written == next_index_) return Read::no_new;
        // The slot after the newest is the one the writer fills next, so the oldest safe one is slot_count - 1 back
        // (the count copied at open: the header's own may have been changed).
        const std::uint64_t oldest_held = written > slot_count_ - 1 ? written - (slot_count_ - 1) : 0;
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
        // Checked against the geometry copied at open, never against the header's own (changeable) values.
        const bool plausible =
            ring_index == index && width > 0 && height > 0 && step > 0 &&
            static_cast<std::uint64_t>(step) * static_cast<std::uint64_t>(height) <= slot_payload_bytes_ &&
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
    ++torn_reads_;
    return Read::torn;
}

bool FrameRingReader::writer_alive(std::int64_t now_ns, std::int64_t timeout_ns) const {
    return writer_record_alive(header(), true, now_ns, timeout_ns);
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

}  // namespace kuupvo::ipc
