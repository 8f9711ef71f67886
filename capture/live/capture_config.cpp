#include "capture/live/capture_config.hpp"

#include "common/log.hpp"

namespace kuupvo::capture {

Status check_delivered_size(const std::string& device, const CaptureConfig& config, int width, int height) {
    if (width == config.width && height == config.height) return {};
    return make_error(log::str(device, ": asked for ", config.width, "x", config.height, ", the device gives ", width,
                               "x", height,
                               ": choose a size the device offers (capture.width, capture.height) and "
                               "the calibration of that mode (camera)"));
}

}  // namespace kuupvo::capture
