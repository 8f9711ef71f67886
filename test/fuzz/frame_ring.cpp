// libFuzzer target: the frame ring's reader over a segment whose header and slot headers are the fuzzer's bytes
// (what another process that may write the segment could put there). Bytes [0, 128) replace the ring header, then
// 128 bytes each replace the first two slot headers. A reader mapped before, and one opened after the change, must
// return a frame, nothing or a torn read, never fault or stall; the writer must go on writing.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <opencv2/core.hpp>

#include "ipc/frame_ring/frame_ring.hpp"
#include "ipc/frame_ring/frame_ring_layout.hpp"

namespace {

using kuupvo::ipc::FrameRingHeader;
using kuupvo::ipc::FrameRingReader;
using kuupvo::ipc::FrameRingSlotHeader;
using kuupvo::ipc::FrameRingWriter;

constexpr std::uint64_t kPayload = 8 * 8;
constexpr std::uint64_t kStride = (sizeof(FrameRingSlotHeader) + kPayload + 63) / 64 * 64;

struct Ring {
    std::string name = "/kuupvo-fuzz-" + std::to_string(getpid());
    std::unique_ptr<FrameRingWriter> writer;
    std::unique_ptr<FrameRingReader> reader;
    char* segment = nullptr;  ///< a writable mapping of the whole segment, as another process would have
    std::string pristine;     ///< the header bytes as the writer made them
    std::size_t size = 0;

    Ring() {
        FrameRingWriter::unlink(name);
        kuupvo::ipc::FrameRingOptions options{name, 2, kPayload};
        options.group = "";
        auto created = FrameRingWriter::create(options, 0);
        auto opened = FrameRingReader::open(name);
        if (!created || !opened) std::abort();  // the fuzzer cannot work without its ring
        writer = std::move(*created);
        reader = std::move(*opened);
        const int fd = shm_open(name.c_str(), O_RDWR, 0);
        struct stat st {};
        fstat(fd, &st);
        size = static_cast<std::size_t>(st.st_size);
        segment = static_cast<char*>(mmap(nullptr, size, PROT_READ | PROT_WRITE, MAP_SHARED, fd, 0));
        close(fd);
        pristine.assign(segment, sizeof(FrameRingHeader));
    }
    ~Ring() { FrameRingWriter::unlink(name); }

    void overwrite(const std::uint8_t* data, std::size_t size_in) {
        const std::size_t header = std::min(size_in, sizeof(FrameRingHeader));
        std::memcpy(segment, data, header);
        for (std::size_t slot = 0; slot < 2; ++slot) {
            const std::size_t from = sizeof(FrameRingHeader) + slot * sizeof(FrameRingSlotHeader);
            if (size_in <= from) return;
            const std::size_t bytes = std::min(size_in - from, sizeof(FrameRingSlotHeader));
            std::memcpy(segment + sizeof(FrameRingHeader) + slot * kStride, data + from, bytes);
        }
    }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    static Ring ring;
    static kuupvo::Frame frame = [] {
        kuupvo::Frame f;
        f.image = cv::Mat(8, 8, CV_8UC1, cv::Scalar(1));
        f.source = "fuzz";
        return f;
    }();
    std::memcpy(ring.segment, ring.pristine.data(), ring.pristine.size());
    (void)ring.writer->write(frame, 0);
    ring.overwrite(data, size);

    kuupvo::Frame out;
    for (int read = 0; read < 2; ++read) (void)ring.reader->read_newest(out);
    (void)ring.reader->writer_alive(0, 1'000'000'000);
    if (auto fresh = FrameRingReader::open(ring.name)) {
        (void)(*fresh)->read_newest(out);
        (void)(*fresh)->writer_alive(0, 1'000'000'000);
    }
    (void)ring.writer->write(frame, 0);
    (void)ring.reader->read_newest(out);
    return 0;
}
