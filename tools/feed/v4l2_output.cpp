#include "tools/feed/v4l2_output.hpp"

#include <cerrno>
#include <cmath>
#include <cstring>

#include <fcntl.h>
#include <linux/videodev2.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include "capture/v4l2/xioctl.hpp"
#include "common/log.hpp"

namespace kuupvo::feed {
using capture::xioctl;

Result<std::unique_ptr<V4l2Output>> V4l2Output::open(const std::string& device, int width, int height, double fps) {
    const int fd = ::open(device.c_str(), O_RDWR | O_CLOEXEC);
    if (fd < 0) return make_error(device + ": cannot open: " + std::strerror(errno));
    std::unique_ptr<V4l2Output> output(new V4l2Output(device, fd, width, height));
    const auto failed = [&](const std::string& what) {
        return make_error(device + ": " + what + ": " + std::strerror(errno));
    };

    v4l2_capability caps{};
    if (xioctl(fd, VIDIOC_QUERYCAP, &caps) != 0) return failed("not a V4L2 device (VIDIOC_QUERYCAP)");
    const std::uint32_t device_caps = (caps.capabilities & V4L2_CAP_DEVICE_CAPS) ? caps.device_caps : caps.capabilities;
    if (!(device_caps & V4L2_CAP_VIDEO_OUTPUT))
        return make_error(device + ": not a video output device (a v4l2loopback device takes frames; is it one?)");

    v4l2_format format{};
    format.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
    format.fmt.pix.width = static_cast<std::uint32_t>(width);
    format.fmt.pix.height = static_cast<std::uint32_t>(height);
    format.fmt.pix.pixelformat = V4L2_PIX_FMT_GREY;
    format.fmt.pix.field = V4L2_FIELD_NONE;
    format.fmt.pix.bytesperline = static_cast<std::uint32_t>(width);
    format.fmt.pix.sizeimage = static_cast<std::uint32_t>(width * height);
    format.fmt.pix.colorspace = V4L2_COLORSPACE_RAW;
    if (xioctl(fd, VIDIOC_S_FMT, &format) != 0) return failed(log::str("VIDIOC_S_FMT GREY ", width, "x", height));
    if (format.fmt.pix.pixelformat != V4L2_PIX_FMT_GREY || static_cast<int>(format.fmt.pix.width) != width ||
        static_cast<int>(format.fmt.pix.height) != height) {
        return make_error(log::str(device, ": asked for GREY ", width, "x", height, ", the device set ",
                                   format.fmt.pix.width, "x", format.fmt.pix.height, " (another writer's format?)"));
    }

    v4l2_streamparm parm{};
    parm.type = V4L2_BUF_TYPE_VIDEO_OUTPUT;
    parm.parm.output.timeperframe.numerator = 1000;
    parm.parm.output.timeperframe.denominator = static_cast<std::uint32_t>(std::lround(fps * 1000.0));
    if (xioctl(fd, VIDIOC_S_PARM, &parm) != 0)
        log::warn("feed", log::str(device, ": frame rate ", fps, " Hz not set: ", std::strerror(errno)));
    return output;
}

V4l2Output::~V4l2Output() { close(fd_); }

Status V4l2Output::write(const cv::Mat& grey) {
    if (grey.type() != CV_8UC1 || grey.cols != width_ || grey.rows != height_ || !grey.isContinuous()) {
        return make_error(log::str(device_, ": a ", grey.cols, "x", grey.rows, " image of type ", grey.type(),
                                   " is not the GREY ", width_, "x", height_, " the device was set to"));
    }
    const std::size_t size = static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_);
    ssize_t written;
    do {
        written = ::write(fd_, grey.data, size);
    } while (written < 0 && errno == EINTR);
    if (written < 0) return make_error(device_ + ": write failed: " + std::strerror(errno));
    if (static_cast<std::size_t>(written) != size)
        return make_error(log::str(device_, ": wrote ", written, " of ", size, " bytes"));
    return {};
}

}  // namespace kuupvo::feed
