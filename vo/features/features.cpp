#include "vo/features/features.hpp"

#include <string>

#include "common/log.hpp"

namespace kuupvo::vo {

Status check_detect_input(std::string_view front_end, const cv::Mat& image, const cv::Mat& mask) {
    if (image.empty()) return make_error(std::string(front_end) + ": the image is empty");
    if (image.type() != CV_8UC1)
        return make_error(log::str(front_end, ": expected a grey 8-bit image (CV_8UC1), got OpenCV type ", image.type(),
                                   " with ", image.channels(), " channels"));
    if (!mask.empty() && (mask.type() != CV_8UC1 || mask.size() != image.size()))
        return make_error(log::str(front_end, ": the mask must be CV_8UC1 of the image's size ", image.cols, "x",
                                   image.rows, ", got ", mask.cols, "x", mask.rows));
    return {};
}

}  // namespace kuupvo::vo
