#pragma once
// The images a calibration is made from: every image file of a folder, in name order, or every n-th frame of a
// video, as grey images of one size.
#include <functional>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "common/result.hpp"

namespace kuupvo::calibrate {

struct InputImage {
    std::string name;  ///< the file name, or "frame N" of a video (N counts from 0)
    cv::Mat grey;      ///< CV_8UC1
};

struct InputSummary {
    int images = 0;                    ///< images handed to the callback
    cv::Size size;                     ///< their common size
    std::vector<std::string> skipped;  ///< files that could not be read as images, left out
};

/// Calls `use` with each image of `path` (a folder of images, or a video file of which every `every`-th frame is
/// used). Errors: a path that is neither, a folder that cannot be listed or holds no images, a file that is no
/// video, images of different sizes, nothing readable at all.
Result<InputSummary> for_each_image(const std::string& path, int every,
                                    const std::function<void(const InputImage&)>& use);

}  // namespace kuupvo::calibrate
