#pragma once
// One image from a camera or a dataset, as it travels from a FrameSource to the VO pipeline.
#include <cstdint>
#include <string>

#include <opencv2/core/mat.hpp>

#include "common/timestamp.hpp"

namespace kuupvo {

struct Frame {
    cv::Mat image;           ///< 8-bit, greyscale (CV_8UC1) or BGR (CV_8UC3) as the source delivers it
    Timestamp capture_time;  ///< exposure time: CLOCK_MONOTONIC live, the dataset's clock in replay
    Timestamp written_time;  ///< CLOCK_MONOTONIC when kuupvod's capture thread put it into the frame ring; unset before
    std::uint64_t sequence = 0;  ///< index of the frame in its source, counting frames the source skipped
    std::string source;          ///< which source produced it, e.g. "kitti:/data/00" or "v4l2:/dev/video0"
};

}  // namespace kuupvo
