#include "capture/v4l2/v4l2_camera.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include <fcntl.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include "capture/live/newest_buffer_picker.hpp"
#include "capture/live/pixel_format.hpp"
#include "capture/v4l2/xioctl.hpp"
#include "common/log.hpp"

namespace kuupvo::capture {
namespace {

constexpr const char* kLog = "v4l2";

/// The NVIDIA tegracam controls of the Jetson sensor drivers (tegra-v4l2-camera.h: TEGRA_CAMERA_CID_BASE + n).
constexpr std::uint32_t kTegraCameraCidBase = V4L2_CTRL_CLASS_CAMERA | 0x2000;
constexpr std::uint32_t kTegraGain = kTegraCameraCidBase + 9;
constexpr std::uint32_t kTegraExposure = kTegraCameraCidBase + 10;

std::string errno_text() { return std::strerror(errno); }

class FileDescriptor {
public:
    explicit FileDescriptor(int fd) : fd_(fd) {}
    ~FileDescriptor() {
        if (fd_ >= 0) close(fd_);
    }
    FileDescriptor(const FileDescriptor&) = delete;
    FileDescriptor& operator=(const FileDescriptor&) = delete;
    int get() const { return fd_; }

private:
    int fd_;
};

class MappedBuffer {
public:
    MappedBuffer(void* data, std::size_t length) : data_(data), length_(length) {}
    ~MappedBuffer() {
        if (data_ != MAP_FAILED) munmap(data_, length_);
    }
    MappedBuffer(MappedBuffer&& other) noexcept : data_(other.data_), length_(other.length_) {
        other.data_ = MAP_FAILED;
    }
    MappedBuffer(const MappedBuffer&) = delete;
    MappedBuffer& operator=(const MappedBuffer&) = delete;
    MappedBuffer& operator=(MappedBuffer&&) = delete;
    const std::uint8_t* bytes() const { return static_cast<const std::uint8_t*>(data_); }
    std::size_t length() const { return length_; }

private:
    void* data_;
    std::size_t length_;
};

/// A config setting and the device controls that may carry it, the preferred first; `scale` turns the config
/// value into the control's units.
struct ControlCandidate {
    std::uint32_t id;
    double scale;
};

class V4l2Session final : public CameraSession {
public:
    V4l2Session(std::string device, int fd) : device_(std::move(device)), fd_(fd) {}
    ~V4l2Session() override {
        if (streaming_) {
            int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
            xioctl(fd_.get(), VIDIOC_STREAMOFF, &type);  // nothing to do on failure: the fd closes next
        }
    }

    Status start(const CaptureConfig& config);
    Result<bool> wait_frame(int timeout_ms, Frame& frame, FrameSourceCounters& counters) override;

private:
    std::string fail(const std::string& what) const { return device_ + ": " + what + ": " + errno_text(); }
    Status set_format(const CaptureConfig& config);
    void set_frame_rate(double fps);
    void set_control(const char* setting, double value, std::initializer_list<ControlCandidate> candidates);
    Status map_buffers(int count);
    Status requeue(std::uint32_t index);

    std::string device_;
    FileDescriptor fd_;
    std::vector<MappedBuffer> buffers_;  // after fd_: unmapped before the fd closes
    bool streaming_ = false;
    RawImage layout_;  // size, stride, format of every buffer; bytes set per frame
    NewestBufferPicker picker_;
    bool warned_clock_ = false;
    log::Throttle conversion_warnings_{5.0};
    cv::Mat scratch_;
};

Status V4l2Session::start(const CaptureConfig& config) {
    v4l2_capability caps{};
    if (xioctl(fd_.get(), VIDIOC_QUERYCAP, &caps) != 0) return make_error(fail("not a V4L2 device (VIDIOC_QUERYCAP)"));
    const std::uint32_t device_caps = (caps.capabilities & V4L2_CAP_DEVICE_CAPS) ? caps.device_caps : caps.capabilities;
    if (!(device_caps & V4L2_CAP_VIDEO_CAPTURE)) {
        return make_error(device_ + ": not a single-planar video capture device" +
                          std::string((device_caps & V4L2_CAP_VIDEO_CAPTURE_MPLANE) ? " (multi-planar only)" : ""));
    }
    if (!(device_caps & V4L2_CAP_STREAMING)) return make_error(device_ + ": the device cannot stream (no mmap I/O)");

    if (auto status = set_format(config); !status) return status;
    set_frame_rate(config.fps);
    if (config.exposure_us > 0) {
        v4l2_control manual{V4L2_CID_EXPOSURE_AUTO, V4L2_EXPOSURE_MANUAL};
        v4l2_queryctrl query{};
        query.id = V4L2_CID_EXPOSURE_AUTO;
        if (xioctl(fd_.get(), VIDIOC_QUERYCTRL, &query) == 0 && xioctl(fd_.get(), VIDIOC_S_CTRL, &manual) != 0) {
            log::warn(kLog, device_ + ": manual exposure refused: " + errno_text());
        }
        // V4L2_CID_EXPOSURE_ABSOLUTE counts 100 us; the tegracam exposure counts us; V4L2_CID_EXPOSURE has
        // driver-defined units (lines on the mainline imx219), so it is the last resort.
        set_control("exposure_us", config.exposure_us,
                    {{V4L2_CID_EXPOSURE_ABSOLUTE, 0.01}, {kTegraExposure, 1.0}, {V4L2_CID_EXPOSURE, 1.0}});
    }
    if (config.gain > 0) {
        set_control("gain", config.gain, {{V4L2_CID_ANALOGUE_GAIN, 1.0}, {kTegraGain, 1.0}, {V4L2_CID_GAIN, 1.0}});
    }
    layout_.alignment = config.raw_msb_aligned ? SampleAlignment::high_bits : SampleAlignment::low_bits;

    if (auto status = map_buffers(config.buffer_count); !status) return status;
    int type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    if (xioctl(fd_.get(), VIDIOC_STREAMON, &type) != 0) return make_error(fail("VIDIOC_STREAMON failed"));
    streaming_ = true;
    log::info(kLog, log::str(device_, ": streaming ", layout_.width, "x", layout_.height, " ",
                             config::name_of(layout_.format, kPixelFormatNames), " in ", buffers_.size(), " buffers"));
    return {};
}

Status V4l2Session::set_format(const CaptureConfig& config) {
    v4l2_format format{};
    format.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    format.fmt.pix.width = static_cast<std::uint32_t>(config.width);
    format.fmt.pix.height = static_cast<std::uint32_t>(config.height);
    format.fmt.pix.pixelformat = v4l2_fourcc_of(config.pixel_format);
    format.fmt.pix.field = V4L2_FIELD_NONE;
    if (xioctl(fd_.get(), VIDIOC_S_FMT, &format) != 0) return make_error(fail("VIDIOC_S_FMT failed"));
    const auto delivered = pixel_format_of_v4l2_fourcc(format.fmt.pix.pixelformat);
    if (!delivered) {
        return make_error(device_ + ": asked for " +
                          std::string(config::name_of(config.pixel_format, kPixelFormatNames)) +
                          ", the device offers " + fourcc_text(format.fmt.pix.pixelformat) +
                          ", which kuupvo cannot convert (capture.pixel_format)");
    }
    if (*delivered != config.pixel_format) {
        log::warn(kLog, device_ + ": asked for " +
                            std::string(config::name_of(config.pixel_format, kPixelFormatNames)) +
                            ", using the device's " + fourcc_text(format.fmt.pix.pixelformat));
    }
    if (auto size = check_delivered_size(device_, config, static_cast<int>(format.fmt.pix.width),
                                         static_cast<int>(format.fmt.pix.height));
        !size) {
        return size;
    }
    layout_.width = static_cast<int>(format.fmt.pix.width);
    layout_.height = static_cast<int>(format.fmt.pix.height);
    layout_.bytes_per_line = static_cast<int>(format.fmt.pix.bytesperline);
    layout_.format = *delivered;
    return {};
}

void V4l2Session::set_frame_rate(double fps) {
    v4l2_streamparm parm{};
    parm.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    if (xioctl(fd_.get(), VIDIOC_G_PARM, &parm) != 0 || !(parm.parm.capture.capability & V4L2_CAP_TIMEPERFRAME)) {
        log::warn(kLog, log::str(device_, ": the device does not take a frame rate; capture.fps ", fps,
                                 " is left to its mode"));
        return;
    }
    parm.parm.capture.timeperframe.numerator = 1000;
    parm.parm.capture.timeperframe.denominator = static_cast<std::uint32_t>(std::lround(fps * 1000.0));
    if (xioctl(fd_.get(), VIDIOC_S_PARM, &parm) != 0) {
        log::warn(kLog, log::str(device_, ": frame rate ", fps, " Hz refused: ", errno_text()));
        return;
    }
    const auto& set = parm.parm.capture.timeperframe;
    if (set.numerator > 0) {
        const double got = static_cast<double>(set.denominator) / set.numerator;
        if (std::abs(got - fps) > 0.01 * fps)
            log::warn(kLog, log::str(device_, ": frame rate ", got, " Hz, not ", fps));
    }
}

void V4l2Session::set_control(const char* setting, double value, std::initializer_list<ControlCandidate> candidates) {
    for (const auto& candidate : candidates) {
        v4l2_queryctrl query{};
        query.id = candidate.id;
        if (xioctl(fd_.get(), VIDIOC_QUERYCTRL, &query) != 0 || (query.flags & V4L2_CTRL_FLAG_DISABLED)) continue;
        const auto wanted = static_cast<std::int64_t>(std::llround(value * candidate.scale));
        const char* name = reinterpret_cast<const char*>(query.name);
        if (query.type != V4L2_CTRL_TYPE_INTEGER64 && (wanted < query.minimum || wanted > query.maximum)) {
            log::warn(kLog, log::str(device_, ": capture.", setting, " ", value, " gives control '", name, "' ", wanted,
                                     ", outside its range [", query.minimum, ", ", query.maximum, "]; left unchanged"));
            return;
        }
        v4l2_ext_control control{};
        control.id = candidate.id;
        if (query.type == V4L2_CTRL_TYPE_INTEGER64) {
            control.value64 = wanted;
        } else {
            control.value = static_cast<std::int32_t>(wanted);
        }
        v4l2_ext_controls controls{};
        controls.which = V4L2_CTRL_WHICH_CUR_VAL;
        controls.count = 1;
        controls.controls = &control;
        if (xioctl(fd_.get(), VIDIOC_S_EXT_CTRLS, &controls) != 0) {
            log::warn(kLog, log::str(device_, ": control '", name, "' refused ", wanted, " (capture.", setting,
                                     "): ", errno_text()));
        } else {
            log::info(kLog, log::str(device_, ": control '", name, "' set to ", wanted));
        }
        return;
    }
    log::warn(kLog, log::str(device_, ": the device has no control for capture.", setting, "; it is ignored"));
}

Status V4l2Session::map_buffers(int count) {
    v4l2_requestbuffers request{};
    request.count = static_cast<std::uint32_t>(count);
    request.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    request.memory = V4L2_MEMORY_MMAP;
    if (xioctl(fd_.get(), VIDIOC_REQBUFS, &request) != 0) return make_error(fail("VIDIOC_REQBUFS (mmap) failed"));
    if (request.count < 2) return make_error(log::str(device_, ": only ", request.count, " buffer granted, 2 needed"));
    buffers_.reserve(request.count);
    for (std::uint32_t i = 0; i < request.count; ++i) {
        v4l2_buffer buffer{};
        buffer.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
        buffer.memory = V4L2_MEMORY_MMAP;
        buffer.index = i;
        if (xioctl(fd_.get(), VIDIOC_QUERYBUF, &buffer) != 0) return make_error(fail("VIDIOC_QUERYBUF failed"));
        void* data = mmap(nullptr, buffer.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd_.get(), buffer.m.offset);
        if (data == MAP_FAILED) return make_error(fail("mmap of a buffer failed"));
        buffers_.emplace_back(data, buffer.length);
        if (auto status = requeue(i); !status) return status;
    }
    return {};
}

Status V4l2Session::requeue(std::uint32_t index) {
    v4l2_buffer buffer{};
    buffer.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
    buffer.memory = V4L2_MEMORY_MMAP;
    buffer.index = index;
    if (xioctl(fd_.get(), VIDIOC_QBUF, &buffer) != 0) return make_error(fail("VIDIOC_QBUF failed"));
    return {};
}

Result<bool> V4l2Session::wait_frame(int timeout_ms, Frame& frame, FrameSourceCounters& counters) {
    pollfd waiting{fd_.get(), POLLIN, 0};
    const int ready = poll(&waiting, 1, timeout_ms);
    if (ready < 0) {
        if (errno == EINTR) return false;
        return make_error(fail("poll failed"));
    }
    if (ready == 0) return false;
    if (!(waiting.revents & POLLIN) && (waiting.revents & (POLLERR | POLLHUP | POLLNVAL))) {
        return make_error(device_ + ": the device reports an error (unplugged or stopped)");
    }

    // Drain everything the driver has filled: keep the newest good buffer, hand the older ones straight back.
    std::optional<v4l2_buffer> newest;
    for (;;) {
        v4l2_buffer buffer{};
        buffer.type = V4L2_BUF_TYPE_VIDEO_CAPTURE;
        buffer.memory = V4L2_MEMORY_MMAP;
        if (xioctl(fd_.get(), VIDIOC_DQBUF, &buffer) != 0) {
            if (errno == EAGAIN) break;
            return make_error(fail("VIDIOC_DQBUF failed"));
        }
        if (buffer.index >= buffers_.size()) return make_error(device_ + ": the driver returned an unknown buffer");
        const bool good = !(buffer.flags & V4L2_BUF_FLAG_ERROR);
        if (const auto back = picker_.offer(buffer.index, buffer.sequence, good, counters)) {
            if (auto status = requeue(static_cast<std::uint32_t>(*back)); !status) return status.error();
        }
        if (good) newest = buffer;
    }
    if (!picker_.take_newest()) return false;

    const MappedBuffer& mapped = buffers_[newest->index];
    RawImage raw = layout_;
    const std::size_t used = newest->bytesused > 0 ? newest->bytesused : mapped.length();
    raw.bytes = std::span<const std::uint8_t>(mapped.bytes(), std::min(used, mapped.length()));
    const Status converted = convert_to_grey(raw, frame.image, scratch_);
    if ((newest->flags & V4L2_BUF_FLAG_TIMESTAMP_MASK) == V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC) {
        frame.capture_time = Timestamp::from_ns(static_cast<std::int64_t>(newest->timestamp.tv_sec) * 1'000'000'000 +
                                                static_cast<std::int64_t>(newest->timestamp.tv_usec) * 1000);
    } else {
        if (!warned_clock_) {
            log::warn(kLog, device_ + ": the driver's timestamps are not CLOCK_MONOTONIC; using the dequeue time");
            warned_clock_ = true;
        }
        frame.capture_time = monotonic_clock().now();
    }
    if (auto status = requeue(newest->index); !status) return status.error();
    if (!converted) {
        ++counters.images_skipped;
        conversion_warnings_.warn(kLog, device_ + ": " + converted.message());
        return false;
    }
    return true;
}

}  // namespace

Result<std::unique_ptr<CameraSession>> open_v4l2_session(const CaptureConfig& config) {
    const int fd = open(config.device.c_str(), O_RDWR | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) return make_error(config.device + ": cannot open: " + errno_text());
    auto session = std::make_unique<V4l2Session>(config.device, fd);
    if (auto status = session->start(config); !status) return status.error();
    return std::unique_ptr<CameraSession>(std::move(session));
}

std::unique_ptr<FrameSource> make_v4l2_source(const CaptureConfig& config) {
    return std::make_unique<ReconnectingSource>("v4l2:" + config.device, config,
                                                [config] { return open_v4l2_session(config); });
}

}  // namespace kuupvo::capture
