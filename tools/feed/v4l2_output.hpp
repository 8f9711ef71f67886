#pragma once
// The writing end of a V4L2 output device (v4l2loopback's, so that a recorded sequence shows up as a real camera
// at /dev/videoN for kuupvod and the system test). Frames go out as 8-bit grey with write(2), which v4l2loopback
// turns into capture buffers stamped with CLOCK_MONOTONIC.
#include <memory>
#include <string>

#include <opencv2/core/mat.hpp>

#include "common/result.hpp"

namespace kuupvo::feed {

class V4l2Output {
public:
    /// Opens `device`, checks that it takes output frames, and sets GREY at width x height and the frame rate
    /// (a device that keeps its own rate is only a warning). Errors name the device and the step that failed.
    static Result<std::unique_ptr<V4l2Output>> open(const std::string& device, int width, int height, double fps);
    ~V4l2Output();
    V4l2Output(const V4l2Output&) = delete;
    V4l2Output& operator=(const V4l2Output&) = delete;

    /// Writes one grey image of the size given to open(); an image of another size or type is an error.
    Status write(const cv::Mat& grey);
    const std::string& device() const { return device_; }

private:
    V4l2Output(std::string device, int fd, int width, int height)
        : device_(std::move(device)), fd_(fd), width_(width), height_(height) {}

    std::string device_;
    int fd_;
    int width_;
    int height_;
};

}  // namespace kuupvo::feed
