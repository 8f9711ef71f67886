#include <doctest/doctest.h>

#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

#include <fcntl.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <opencv2/core.hpp>

#include "ipc/frame_ring/frame_ring.hpp"
#include "test/support/ring_name.hpp"

using kuupvo::Frame;
using kuupvo::ipc::FrameRingOptions;
using kuupvo::ipc::FrameRingReader;
using kuupvo::ipc::FrameRingWriter;
using kuupvo::test::RingName;

namespace {
std::int64_t monotonic_ns() {
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

/// Every byte of frame n's image is derived from n, so a torn copy (two frames mixed) is visible.
Frame pattern_frame(std::uint64_t n, int width = 64, int height = 48) {
    Frame f;
    f.image.create(height, width, CV_8UC1);
    for (int r = 0; r < height; ++r)
        for (int c = 0; c < width; ++c) f.image.at<unsigned char>(r, c) = static_cast<unsigned char>(n * 31 + r + c);
    f.sequence = n;
    f.capture_time = kuupvo::Timestamp{static_cast<std::int64_t>(n) * 50'000'000};
    f.source = "test";
    return f;
}

bool matches_pattern(const Frame& f) {
    for (int r = 0; r < f.image.rows; ++r)
        for (int c = 0; c < f.image.cols; ++c)
            if (f.image.at<unsigned char>(r, c) != static_cast<unsigned char>(f.sequence * 31 + r + c)) return false;
    return f.capture_time.ns == static_cast<std::int64_t>(f.sequence) * 50'000'000;
}
}  // namespace

TEST_CASE("frame ring: frames go through whole, newest first, with skips counted") {
    RingName ring("basic");
    auto writer = FrameRingWriter::create({ring.name, 4, 64 * 48}, 0);
    REQUIRE_MESSAGE(writer.ok(), writer.message());
    auto reader = FrameRingReader::open(ring.name);
    REQUIRE_MESSAGE(reader.ok(), reader.message());

    Frame out;
    CHECK((*reader)->read_newest(out) == FrameRingReader::Read::no_new);
    for (std::uint64_t n = 0; n < 3; ++n)
        REQUIRE((*writer)->write(pattern_frame(n), 1000 + static_cast<std::int64_t>(n)).ok());
    std::uint64_t skipped = 99;
    REQUIRE((*reader)->read_newest(out, &skipped) == FrameRingReader::Read::frame);
    CHECK(out.sequence == 2);
    CHECK(skipped == 2);
    CHECK(out.source == "test");
    CHECK(out.image.size() == cv::Size(64, 48));
    CHECK(matches_pattern(out));
    CHECK(out.written_time.ns == 1002);  // the writer's clock when it wrote the slot, for the loop's latency
    CHECK((*reader)->read_newest(out) == FrameRingReader::Read::no_new);
    REQUIRE((*writer)->write(pattern_frame(3), 0).ok());
    REQUIRE((*reader)->read_newest(out, &skipped) == FrameRingReader::Read::frame);
    CHECK(out.sequence == 3);
    CHECK(skipped == 0);
}

TEST_CASE("frame ring: bad requests are errors") {
    RingName ring("bad");
    CHECK_FALSE(FrameRingWriter::create({"no-slash", 4, 100}, 0).ok());
    CHECK_FALSE(FrameRingWriter::create({ring.name, 1, 100}, 0).ok());
    CHECK_FALSE(FrameRingReader::open(ring.name).ok());  // none exists yet
    auto writer = FrameRingWriter::create({ring.name, 4, 100}, 0);
    REQUIRE(writer.ok());
    const auto too_big = (*writer)->write(pattern_frame(0, 64, 48), 0);
    REQUIRE_FALSE(too_big.ok());
    CHECK(too_big.message().find("does not fit") != std::string::npos);
    Frame float_frame;
    float_frame.image = cv::Mat(4, 4, CV_32FC1, cv::Scalar(0));
    CHECK_FALSE((*writer)->write(float_frame, 0).ok());
    CHECK((*writer)->frames_written() == 0);
}

TEST_CASE("frame ring: a segment that is not a ring is refused") {
    RingName ring("garbage");
    const int fd = shm_open(ring.name.c_str(), O_RDWR | O_CREAT | O_EXCL, 0600);
    REQUIRE(fd >= 0);
    REQUIRE(ftruncate(fd, 4096) == 0);
    close(fd);
    auto reader = FrameRingReader::open(ring.name);
    REQUIRE_FALSE(reader.ok());
    CHECK(reader.message().find("bad magic") != std::string::npos);
    // Nor does a writer trust it or remove it: without the ring's magic it is not known to be kuupvod's.
    auto writer = FrameRingWriter::create({ring.name, 4, 64 * 48}, 0);
    REQUIRE_FALSE(writer.ok());
    CHECK(writer.message().find("is not a kuupvo frame ring (no ring magic)") != std::string::npos);
    CHECK(writer.message().find("mode 0600") != std::string::npos);
    CHECK(ring.exists());
}

TEST_CASE("frame ring: many readers never see a torn frame from a fast writer") {
    RingName ring("stress");
    constexpr std::uint64_t kFrames = 100000;
    auto writer = FrameRingWriter::create({ring.name, 4, 64 * 48}, 0);
    REQUIRE(writer.ok());
    std::vector<Frame> frames;
    for (std::uint64_t n = 0; n < 256; ++n) frames.push_back(pattern_frame(n));

    std::atomic<bool> done{false};
    std::atomic<std::uint64_t> bad{0}, read{0}, out_of_order{0};
    std::vector<std::thread> readers;
    for (int i = 0; i < 3; ++i) {
        readers.emplace_back([&] {
            auto reader = FrameRingReader::open(ring.name);
            if (!reader) {
                bad.fetch_add(1);
                return;
            }
            Frame f;
            std::int64_t last = -1;
            while (!done.load()) {
                if ((*reader)->read_newest(f) != FrameRingReader::Read::frame) {
                    std::this_thread::yield();  // on a small machine the writer needs the core too
                    continue;
                }
                read.fetch_add(1);
                // frame n carries the pattern of n mod 256 and the time of n
                const std::uint64_t n = static_cast<std::uint64_t>(f.capture_time.ns / 50'000'000);
                Frame expected = frames[n % 256];
                bool same = f.image.size() == expected.image.size() && cv::countNonZero(f.image != expected.image) == 0;
                if (!same) bad.fetch_add(1);
                if (static_cast<std::int64_t>(n) <= last) out_of_order.fetch_add(1);
                last = static_cast<std::int64_t>(n);
            }
        });
    }
    for (std::uint64_t n = 0; n < kFrames; ++n) {
        Frame f = frames[n % 256];
        f.capture_time = kuupvo::Timestamp{static_cast<std::int64_t>(n) * 50'000'000};
        f.sequence = n;
        if (!(*writer)->write(f, 0).ok()) bad.fetch_add(1);
        std::this_thread::yield();  // let readers in between writes as well as during them
    }
    done.store(true);
    for (auto& t : readers) t.join();
    CHECK(bad.load() == 0);
    CHECK(out_of_order.load() == 0);
    CHECK(read.load() > 0);
    MESSAGE("readers copied " << read.load() << " whole frames of " << kFrames);
}

TEST_CASE("frame ring: a killed writer is noticed within a second, a restarted one is followed") {
    RingName ring("restart");
    const FrameRingOptions options{ring.name, 4, 64 * 48};
    auto first = FrameRingWriter::create(options, monotonic_ns());
    REQUIRE(first.ok());
    first->reset();  // the ring now exists; the child below takes it over as its writer

    const pid_t child = fork();
    REQUIRE(child >= 0);
    if (child == 0) {
        auto writer = FrameRingWriter::create(options, monotonic_ns());
        if (!writer) _exit(1);
        for (std::uint64_t n = 0;; ++n) {
            (void)(*writer)->write(pattern_frame(n), monotonic_ns());
            usleep(10000);
        }
    }
    auto reader = FrameRingReader::open(ring.name);
    REQUIRE(reader.ok());
    const std::uint64_t generation_before = (*reader)->generation();
    Frame f;
    bool got_frame = false;
    for (int i = 0; i < 200 && !got_frame; ++i) {  // up to 2 s for the child to start writing
        usleep(10000);
        got_frame = (*reader)->read_newest(f) == FrameRingReader::Read::frame;
    }
    REQUIRE(got_frame);
    CHECK((*reader)->writer_alive(monotonic_ns(), 1'000'000'000));

    kill(child, SIGKILL);
    waitpid(child, nullptr, 0);
    const std::int64_t killed_at = monotonic_ns();
    std::int64_t noticed_at = 0;
    while (monotonic_ns() - killed_at < 2'000'000'000) {
        if (!(*reader)->writer_alive(monotonic_ns(), 500'000'000)) {
            noticed_at = monotonic_ns();
            break;
        }
        usleep(10000);
    }
    REQUIRE(noticed_at != 0);
    CHECK(noticed_at - killed_at < 1'000'000'000);

    // A new writer of the same geometry takes the segment over: same mapping, new generation, fresh frames.
    auto restarted = FrameRingWriter::create(options, monotonic_ns());
    REQUIRE(restarted.ok());
    CHECK_FALSE((*reader)->replaced());
    CHECK((*reader)->generation() > generation_before);
    REQUIRE((*restarted)->write(pattern_frame(7), monotonic_ns()).ok());
    REQUIRE((*reader)->read_newest(f) == FrameRingReader::Read::frame);
    CHECK(f.sequence == 7);
    CHECK((*reader)->writer_alive(monotonic_ns(), 1'000'000'000));

    // One of another geometry replaces the segment, which the reader is told so it can open it again.
    restarted->reset();
    auto bigger = FrameRingWriter::create({ring.name, 8, 128 * 96}, monotonic_ns());
    REQUIRE(bigger.ok());
    CHECK((*reader)->replaced());
    auto reopened = FrameRingReader::open(ring.name);
    REQUIRE(reopened.ok());
    CHECK((*reopened)->slot_count() == 8);
}
