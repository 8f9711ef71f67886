#include "tools/synth/sensor.hpp"

#include <algorithm>
#include <cmath>

#include "tools/synth/random.hpp"

namespace kuupvo::synth {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr std::uint64_t kSensorNoiseStream = 6;
constexpr int kEncodingSteps = 4096;

}  // namespace

SensorEncoder::SensorEncoder(const SensorParams& sensor, std::uint64_t seed) : sensor_(sensor), seed_(seed) {
    encoding_.resize(kEncodingSteps + 2);
    for (int i = 0; i <= kEncodingSteps + 1; ++i) {
        const double x = std::min(1.0, static_cast<double>(i) / kEncodingSteps);
        encoding_[static_cast<std::size_t>(i)] = static_cast<float>(255.0 * std::pow(x, 1.0 / sensor.gamma));
    }
}

cv::Mat SensorEncoder::encode(const cv::Mat& radiance, int frame, double t) const {
    const SensorParams& s = sensor_;
    const double gain = s.gain * (1.0 + s.exposure_variation * std::sin(2 * kPi * t / s.exposure_period_s));
    cv::Mat grey(radiance.rows, radiance.cols, CV_8UC1);
    Rng noise(seed_ ^ mix64(static_cast<std::uint64_t>(frame)), kSensorNoiseStream);
    // Near-Gaussian noise from the sum of four uniform 16-bit draws (variance 4/12), scaled to unit deviation.
    const float noise_scale = static_cast<float>(s.noise_sigma * std::sqrt(3.0));
    const float steps = static_cast<float>(kEncodingSteps);
    for (int v = 0; v < radiance.rows; ++v) {
        const float* in = radiance.ptr<float>(v);
        std::uint8_t* out = grey.ptr<std::uint8_t>(v);
        for (int u = 0; u < radiance.cols; ++u) {
            const float x = std::clamp(in[u] * static_cast<float>(gain), 0.0f, 1.0f) * steps;
            const int i = static_cast<int>(x);
            const float f = x - static_cast<float>(i);
            float value =
                encoding_[static_cast<std::size_t>(i)] * (1 - f) + encoding_[static_cast<std::size_t>(i) + 1] * f;
            if (noise_scale > 0) {
                const std::uint64_t r = noise.next();
                const float sum =
                    static_cast<float>((r & 0xffff) + ((r >> 16) & 0xffff) + ((r >> 32) & 0xffff) + (r >> 48));
                value += noise_scale * (sum * (1.0f / 65536.0f) - 2.0f);
            }
            out[u] = static_cast<std::uint8_t>(std::clamp(value, 0.0f, 255.0f) + 0.5f);
        }
    }
    return grey;
}

}  // namespace kuupvo::synth
