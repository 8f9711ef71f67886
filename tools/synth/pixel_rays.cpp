#include "tools/synth/pixel_rays.hpp"

#include <limits>

namespace kuupvo::synth {

std::vector<Eigen::Vector3f> pixel_bearings(const vo::CameraModel& camera) {
    const int width = camera.width(), height = camera.height();
    std::vector<Eigen::Vector3f> bearings(static_cast<std::size_t>(width) * static_cast<std::size_t>(height));
    for (int v = 0; v < height; ++v) {
        for (int u = 0; u < width; ++u) {
            const auto ray = camera.unproject(Eigen::Vector2d(u, v));
            bearings[static_cast<std::size_t>(v) * width + u] =
                ray ? Eigen::Vector3f(ray->cast<float>())
                    : Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
        }
    }
    return bearings;
}

}  // namespace kuupvo::synth
