#pragma once
// The camera's sensor: scene radiance to 8-bit grey levels through exposure (gain and its slow automatic
// changes), the output gamma and read noise. Terrain sequences and board views go through the same one.
#include <cstdint>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "tools/synth/synth_params.hpp"

namespace kuupvo::synth {

class SensorEncoder {
public:
    SensorEncoder(const SensorParams& sensor, std::uint64_t seed);

    /// The grey image (CV_8UC1) of a radiance image (CV_32FC1, about 0..1) taken as frame `frame` at time `t` [s];
    /// the noise depends on the seed and the frame only, so a frame renders the same every time.
    cv::Mat encode(const cv::Mat& radiance, int frame, double t) const;

private:
    SensorParams sensor_;
    std::uint64_t seed_;
    std::vector<float> encoding_;  ///< radiance -> grey level lookup, gamma included
};

}  // namespace kuupvo::synth
