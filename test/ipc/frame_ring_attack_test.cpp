// The frame ring against a local user who is not kuupvod's: segments planted under its name, header values changed
// under a reader, faked writer records. Where the tests run as root, the other user's part runs as nobody in a
// forked child; elsewhere those tests are skipped (only root can act as a second user).
#include <doctest/doctest.h>

#include <cstring>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <string>

#include <fcntl.h>
#include <grp.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <opencv2/core.hpp>

#include "ipc/frame_ring/frame_ring.hpp"
#include "ipc/frame_ring/frame_ring_layout.hpp"
#include "test/support/ring_name.hpp"

using kuupvo::Frame;
using kuupvo::ipc::FrameRingHeader;
using kuupvo::ipc::FrameRingOptions;
using kuupvo::ipc::FrameRingReader;
using kuupvo::ipc::FrameRingSlotHeader;
using kuupvo::ipc::FrameRingWriter;
using kuupvo::test::RingName;

namespace {

constexpr uid_t kNobody = 65534;
constexpr std::uint64_t kPayload = 64 * 48;

bool running_as_root() { return geteuid() == 0; }

std::int64_t monotonic_ns() {
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

Frame grey_frame(std::uint64_t sequence) {
    Frame f;
    f.image = cv::Mat(48, 64, CV_8UC1, cv::Scalar(static_cast<double>(sequence % 200)));
    f.sequence = sequence;
    f.source = "test";
    return f;
}

/// Runs `attack` as nobody in a child process; its return value is the child's exit code (-1: it could not drop to
/// nobody, -2: it died of a signal).
int as_nobody(const std::function<int()>& attack) {
    const pid_t child = fork();
    if (child == 0) {
        if (setgroups(0, nullptr) != 0 || setgid(kNobody) != 0 || setuid(kNobody) != 0) _exit(255);
        _exit(attack());
    }
    int status = 0;
    if (child < 0 || waitpid(child, &status, 0) != child) return -1;
    if (WIFSIGNALED(status)) return -2;
    return WEXITSTATUS(status) == 255 ? -1 : WEXITSTATUS(status);
}

struct stat shm_stat(const std::string& name) {
    struct stat st {};
    ::stat(("/dev/shm" + name).c_str(), &st);
    return st;
}

/// Changes the segment through a writable mapping of its own, as any process that may write it can.
bool change_segment(const std::string& name, const std::function<void(FrameRingHeader&, char* slots)>& change) {
    const int fd = shm_open(name.c_str(), O_RDWR, 0);
    if (fd < 0) return false;
    struct stat st {};
    fstat(fd, &st);
    void* address = mmap(nullptr, static_cast<std::size_t>(st.st_size), PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0);
    close(fd);
    if (address == MAP_FAILED) return false;
    auto* h = static_cast<FrameRingHeader*>(address);
    change(*h, static_cast<char*>(address) + sizeof(FrameRingHeader));
    munmap(address, static_cast<std::size_t>(st.st_size));
    return true;
}

FrameRingSlotHeader& slot_at(const FrameRingHeader& h, char* slots, std::uint64_t index) {
    return *reinterpret_cast<FrameRingSlotHeader*>(slots + (index % h.slot_count) * h.slot_stride_bytes);
}

/// A segment with a ring's header written by hand (what a planted or foreign ring looks like), `mode` after fchmod.
bool plant_ring(const std::string& name, unsigned mode, const std::function<void(FrameRingHeader&)>& fill) {
    const int fd = shm_open(name.c_str(), O_RDWR | O_CREAT | O_EXCL, 0600);
    if (fd < 0) return false;
    const std::uint64_t stride = (sizeof(FrameRingSlotHeader) + kPayload + 63) / 64 * 64;
    const bool sized =
        ftruncate(fd, static_cast<off_t>(sizeof(FrameRingHeader) + 4 * stride)) == 0 && fchmod(fd, mode) == 0;
    close(fd);
    return sized && change_segment(name, [&](FrameRingHeader& h, char*) {
               h.magic = kuupvo::ipc::kFrameRingMagic;
               h.version = kuupvo::ipc::kFrameRingVersion;
               h.slot_count = 4;
               h.slot_payload_bytes = kPayload;
               h.slot_stride_bytes = stride;
               fill(h);
           });
}

/// Field 22 of /proc/PID/stat, for faking a record that names a live process exactly.
std::uint64_t start_ticks_of(pid_t pid) {
    std::ifstream file("/proc/" + std::to_string(pid) + "/stat");
    const std::string text((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
    const auto close_paren = text.rfind(')');
    if (close_paren == std::string::npos) return 0;
    std::size_t at = close_paren;
    for (int field = 2; field < 22 && at != std::string::npos; ++field) at = text.find(' ', at + 1);
    return at == std::string::npos ? 0 : std::stoull(text.substr(at + 1));
}

}  // namespace

TEST_CASE("frame ring: geometry changed in the header after open is not followed by a reader") {
    RingName ring("geometry");
    auto writer = FrameRingWriter::create({ring.name, 4, kPayload}, 0);
    REQUIRE_MESSAGE(writer.ok(), writer.message());
    auto reader = FrameRingReader::open(ring.name);
    REQUIRE(reader.ok());
    // Each of these faulted a reader that re-read the geometry: SIGFPE (index % 0), SIGSEGV (a slot beyond the
    // mapping), SIGBUS (a copy past the segment's end).
    const std::vector<std::function<void(FrameRingHeader&)>> attacks{
        [](FrameRingHeader& h) { h.slot_count = 0; },
        [](FrameRingHeader& h) { h.slot_stride_bytes = std::uint64_t{1} << 40; },
        [](FrameRingHeader& h) { h.slot_payload_bytes = std::uint64_t{1} << 40; },
        [](FrameRingHeader& h) { h.slot_count = std::numeric_limits<std::uint32_t>::max(); },
    };
    Frame out;
    for (std::size_t n = 0; n < attacks.size(); ++n) {
        REQUIRE(change_segment(ring.name, [&](FrameRingHeader& h, char*) { attacks[n](h); }));
        REQUIRE((*writer)->write(grey_frame(n), 0).ok());
        REQUIRE((*reader)->read_newest(out) == FrameRingReader::Read::frame);
        CHECK(out.sequence == n);
        CHECK(out.image.size() == cv::Size(64, 48));
    }
    CHECK((*reader)->slot_count() == 4);
    CHECK((*reader)->torn_reads() == 0);
}

TEST_CASE("frame ring: a slot header that does not fit the geometry is a torn frame, counted and skipped") {
    RingName ring("slot");
    auto writer = FrameRingWriter::create({ring.name, 4, kPayload}, 0);
    REQUIRE(writer.ok());
    auto reader = FrameRingReader::open(ring.name);
    REQUIRE(reader.ok());
    REQUIRE((*writer)->write(grey_frame(0), 0).ok());
    REQUIRE(change_segment(ring.name, [](FrameRingHeader& h, char* slots) {
        FrameRingSlotHeader& s = slot_at(h, slots, 0);
        s.width = 100000;  // 100000 x 100000 bytes would be copied from a slot of 3072
        s.height = 100000;
        s.step = 100000;
    }));
    Frame out;
    CHECK((*reader)->read_newest(out) == FrameRingReader::Read::torn);
    REQUIRE(change_segment(ring.name, [](FrameRingHeader& h, char* slots) {
        FrameRingSlotHeader& s = slot_at(h, slots, 0);
        s.width = 64;
        s.height = 48;
        s.step = 64;
        s.cv_type = CV_32FC1;  // a type whose rows are four times the step
    }));
    CHECK((*reader)->read_newest(out) == FrameRingReader::Read::torn);
    CHECK((*reader)->torn_reads() == 2);
    REQUIRE((*writer)->write(grey_frame(1), 0).ok());  // the writer's next frame goes through
    REQUIRE((*reader)->read_newest(out) == FrameRingReader::Read::frame);
    CHECK(out.sequence == 1);
}

TEST_CASE("frame ring: frames_written set to 2^64-1 stalls neither the writer nor a reader") {
    RingName ring("stall");
    auto writer = FrameRingWriter::create({ring.name, 4, kPayload}, 0);
    REQUIRE(writer.ok());
    auto reader = FrameRingReader::open(ring.name);
    REQUIRE(reader.ok());
    REQUIRE((*writer)->write(grey_frame(0), 0).ok());
    Frame out;
    REQUIRE((*reader)->read_newest(out) == FrameRingReader::Read::frame);
    // A frame that looks like the newest of 2^64-1: once read, a reader that trusted the count would wait for
    // frame 2^64-1 forever while the writer's count wrapped to 0.
    constexpr std::uint64_t kLast = std::numeric_limits<std::uint64_t>::max();
    REQUIRE(change_segment(ring.name, [&](FrameRingHeader& h, char* slots) {
        FrameRingSlotHeader& fake = slot_at(h, slots, kLast - 1);
        std::memcpy(static_cast<void*>(&fake), &slot_at(h, slots, 0), sizeof fake);
        fake.ring_index = kLast - 1;
        h.frames_written.store(kLast);
    }));
    CHECK((*reader)->read_newest(out) == FrameRingReader::Read::frame);  // the planted one: it fits the geometry
    REQUIRE((*writer)->write(grey_frame(1), 0).ok());
    CHECK((*writer)->frames_written() == 2);                            // the writer counts for itself
    CHECK((*reader)->read_newest(out) == FrameRingReader::Read::torn);  // the count went back: followed from here
    REQUIRE((*writer)->write(grey_frame(2), 0).ok());
    REQUIRE((*reader)->read_newest(out) == FrameRingReader::Read::frame);
    CHECK(out.sequence == 2);
    CHECK((*reader)->torn_reads() == 1);
}

TEST_CASE("frame ring: a reader refuses a header that does not fit its segment, and one that others may write") {
    struct Case {
        const char* what;
        std::function<void(FrameRingHeader&)> fill;
    };
    const std::vector<Case> cases{
        {"no slots", [](FrameRingHeader& h) { h.slot_count = 0; }},
        {"slots past the end", [](FrameRingHeader& h) { h.slot_count = 5; }},
        {"overflowing slot count times stride",
         [](FrameRingHeader& h) {
             h.slot_count = 1U << 31;
             h.slot_stride_bytes = std::uint64_t{1} << 33;  // 2^64: wraps to 0 when multiplied
         }},
        {"misaligned stride", [](FrameRingHeader& h) { h.slot_stride_bytes += 8; }},
        {"payload beyond the stride", [](FrameRingHeader& h) { h.slot_payload_bytes = h.slot_stride_bytes; }},
    };
    for (const Case& c : cases) {
        CAPTURE(c.what);
        RingName ring("refused");
        REQUIRE(plant_ring(ring.name, 0600, c.fill));
        auto reader = FrameRingReader::open(ring.name);
        REQUIRE_FALSE(reader.ok());
        CHECK(reader.message().find("header does not match its size") != std::string::npos);
    }
    RingName ring("writable");
    REQUIRE(plant_ring(ring.name, 0666, [](FrameRingHeader&) {}));
    auto reader = FrameRingReader::open(ring.name);
    REQUIRE_FALSE(reader.ok());
    CHECK(reader.message().find("others than its owner may write it (mode 0666") != std::string::npos);
}

TEST_CASE("frame ring: created with the configured mode whatever the umask; a mode readers could write is refused") {
    RingName ring("mode");
    const mode_t old_umask = umask(0077);
    FrameRingOptions options{ring.name, 4, kPayload};
    options.group = "";
    auto writer = FrameRingWriter::create(options, 0);
    umask(old_umask);
    REQUIRE(writer.ok());
    const struct stat st = shm_stat(ring.name);
    CHECK((st.st_mode & 07777) == 0640);
    CHECK(st.st_uid == geteuid());
    CHECK(st.st_gid == getegid());
    writer->reset();

    // This user's ring of another mode is replaced, not widened or reused; its readers are told.
    auto reader = FrameRingReader::open(ring.name);
    REQUIRE(reader.ok());
    options.mode = 0600;
    auto narrower = FrameRingWriter::create(options, 0);
    REQUIRE_MESSAGE(narrower.ok(), narrower.message());
    CHECK((shm_stat(ring.name).st_mode & 07777) == 0600);
    CHECK((*reader)->replaced());

    for (const unsigned mode : {0666U, 0660U, 0400U, 0755U}) {
        options.mode = mode;
        auto refused = FrameRingWriter::create(options, 0);
        REQUIRE_FALSE(refused.ok());
        CHECK(refused.message().find("mode 0" + std::to_string(mode / 64) + std::to_string(mode / 8 % 8) +
                                     std::to_string(mode % 8)) != std::string::npos);
    }
    CHECK(kuupvo::ipc::parse_ring_mode("0640") == std::optional<unsigned>(0640));
    CHECK(kuupvo::ipc::parse_ring_mode("644") == std::optional<unsigned>(0644));
    CHECK_FALSE(kuupvo::ipc::parse_ring_mode("0648").has_value());
    CHECK_FALSE(kuupvo::ipc::parse_ring_mode("06400").has_value());
}

TEST_CASE("frame ring: a writer record is judged by its pid's start time, so a faked heartbeat blocks nobody") {
    RingName ring("record");
    const FrameRingOptions options{ring.name, 4, kPayload};
    auto live = FrameRingWriter::create(options, monotonic_ns());
    REQUIRE(live.ok());
    // The record names this process with its real start time and a fresh heartbeat: a live writer.
    auto second = FrameRingWriter::create(options, monotonic_ns());
    REQUIRE_FALSE(second.ok());
    CHECK(second.message().find("is being written by another running process (pid " + std::to_string(getpid())) !=
          std::string::npos);

    // The same pid with another start time is a pid reused by another process; pid 1 with a heartbeat an hour in
    // the future and no start time is a faked record. Neither keeps a writer out.
    const std::vector<std::function<void(FrameRingHeader&)>> fakes{
        [](FrameRingHeader& h) { h.writer_start_ticks.store(h.writer_start_ticks.load() + 1); },
        [](FrameRingHeader& h) {
            h.writer_pid.store(1);
            h.writer_start_ticks.store(0);
            h.heartbeat_ns.store(monotonic_ns() + 3'600'000'000'000);
        },
        [](FrameRingHeader& h) {
            h.writer_pid.store(1);
            h.writer_start_ticks.store(start_ticks_of(1) + 1);
            h.heartbeat_ns.store(monotonic_ns());
        },
        [](FrameRingHeader& h) {
            h.writer_pid.store(std::numeric_limits<std::int64_t>::max());
            h.heartbeat_ns.store(std::numeric_limits<std::int64_t>::min());
        },
    };
    for (std::size_t n = 0; n < fakes.size(); ++n) {
        CAPTURE(n);
        REQUIRE(change_segment(ring.name, [&](FrameRingHeader& h, char*) { fakes[n](h); }));
        auto reader = FrameRingReader::open(ring.name);
        REQUIRE(reader.ok());
        CHECK_FALSE((*reader)->writer_alive(monotonic_ns(), 1'000'000'000));
        auto taken = FrameRingWriter::create(options, monotonic_ns());
        REQUIRE_MESSAGE(taken.ok(), taken.message());
        CHECK_FALSE((*reader)->replaced());  // taken over, not replaced
    }
}

TEST_CASE("frame ring (as root: nobody plants objects): another user's object under the name is refused and kept" *
          doctest::skip(!running_as_root())) {
    RingName ring("planted");
    // A ring another user made world-writable, with a writer record naming pid 1 exactly and a live heartbeat:
    // before, kuupvod either adopted it or refused to start as if another kuupvod wrote it.
    const std::uint64_t init_start = start_ticks_of(1);
    REQUIRE(as_nobody([&] {
                return plant_ring(ring.name, 0666,
                                  [&](FrameRingHeader& h) {
                                      h.writer_pid.store(1);
                                      h.writer_start_ticks.store(init_start);
                                      h.heartbeat_ns.store(monotonic_ns() + 3'600'000'000'000);
                                      h.generation.store(1);
                                  })
                           ? 0
                           : 1;
            }) == 0);
    const ino_t planted = shm_stat(ring.name).st_ino;
    auto writer = FrameRingWriter::create({ring.name, 4, kPayload}, monotonic_ns());
    REQUIRE_FALSE(writer.ok());
    CHECK(writer.message().find("belongs to another user (owner uid 65534") != std::string::npos);
    CHECK(writer.message().find("mode 0666") != std::string::npos);
    CHECK(writer.message().find("is being written") == std::string::npos);
    CHECK(shm_stat(ring.name).st_ino == planted);

    // An object of another user that is no ring at all (it once was unlinked and replaced).
    RingName other("foreign");
    REQUIRE(as_nobody([&] {
                const int fd = shm_open(other.name.c_str(), O_RDWR | O_CREAT | O_EXCL, 0600);
                return fd >= 0 && write(fd, "precious", 8) == 8 ? 0 : 1;
            }) == 0);
    const ino_t foreign = shm_stat(other.name).st_ino;
    auto refused = FrameRingWriter::create({other.name, 4, kPayload}, 0);
    REQUIRE_FALSE(refused.ok());
    CHECK(refused.message().find("(owner uid 65534") != std::string::npos);
    CHECK(refused.message().find("mode 0600") != std::string::npos);
    CHECK(shm_stat(other.name).st_ino == foreign);
    CHECK(shm_stat(other.name).st_size == 8);
}

TEST_CASE("frame ring (as root: nobody attacks): kuupvod's ring can be neither read nor written by another user" *
          doctest::skip(!running_as_root())) {
    RingName ring("owned");
    FrameRingOptions options{ring.name, 4, kPayload};
    options.group = "";
    auto writer = FrameRingWriter::create(options, 0);
    REQUIRE(writer.ok());
    CHECK(as_nobody([&] { return shm_open(ring.name.c_str(), O_RDONLY, 0) < 0 && errno == EACCES ? 0 : 1; }) == 0);
    CHECK(as_nobody([&] { return shm_open(ring.name.c_str(), O_RDWR, 0) < 0 && errno == EACCES ? 0 : 1; }) == 0);
    CHECK(as_nobody([&] { return shm_unlink(ring.name.c_str()) != 0 ? 0 : 1; }) == 0);  // /dev/shm is sticky
    writer->reset();

    // With mode 0644 others may read (and so watch the camera), but still neither write nor truncate it.
    options.mode = 0644;
    auto readable = FrameRingWriter::create(options, 0);
    REQUIRE(readable.ok());
    CHECK(as_nobody([&] {
              auto reader = FrameRingReader::open(ring.name);
              return reader.ok() && shm_open(ring.name.c_str(), O_RDWR, 0) < 0 ? 0 : 1;
          }) == 0);
}

TEST_CASE("frame ring (as root: nobody writes a ring root reads): every bad header value is skipped, never a fault" *
          doctest::skip(!running_as_root())) {
    RingName ring("hostile");
    REQUIRE(as_nobody([&] {
                FrameRingOptions options{ring.name, 4, kPayload};
                options.mode = 0644;
                options.group = "";
                auto writer = FrameRingWriter::create(options, 0);
                return writer.ok() && (*writer)->write(grey_frame(0), 0).ok() ? 0 : 1;
            }) == 0);
    auto reader = FrameRingReader::open(ring.name);  // owned by nobody, whom a reader of nobody's ring trusts
    REQUIRE_MESSAGE(reader.ok(), reader.message());
    Frame out;
    REQUIRE((*reader)->read_newest(out) == FrameRingReader::Read::frame);

    // The other user rewrites the header and a slot: geometry to 0 and to huge values, a slot claiming a frame
    // far larger than any slot, frames_written at its maximum.
    REQUIRE(as_nobody([&] {
                return change_segment(ring.name,
                                      [](FrameRingHeader& h, char* slots) {
                                          FrameRingSlotHeader& s = slot_at(h, slots, 1);
                                          std::memcpy(static_cast<void*>(&s), &slot_at(h, slots, 0), sizeof s);
                                          s.ring_index = 1;
                                          s.height = 1 << 30;
                                          h.frames_written.store(2);
                                          h.slot_count = 0;
                                          h.slot_stride_bytes = std::uint64_t{1} << 40;
                                          h.slot_payload_bytes = std::uint64_t{1} << 40;
                                      })
                           ? 0
                           : 1;
            }) == 0);
    CHECK((*reader)->read_newest(out) == FrameRingReader::Read::torn);
    REQUIRE(as_nobody([&] {
                return change_segment(ring.name,
                                      [](FrameRingHeader& h, char*) {
                                          h.frames_written.store(std::numeric_limits<std::uint64_t>::max());
                                      })
                           ? 0
                           : 1;
            }) == 0);
    CHECK((*reader)->read_newest(out) == FrameRingReader::Read::torn);
    CHECK((*reader)->torn_reads() == 2);
    CHECK((*reader)->slot_count() == 4);
}
