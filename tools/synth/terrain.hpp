#pragma once
// The lunar-analogue ground: a heightfield on a square grid (world x, y in metres, z up, the origin at its centre),
// made of gentle undulation, craters of many sizes (bowl and raised rim) and scattered boulders, plus the sun's cast
// shadows on it, precomputed once.
//
// The surface is the grid triangulated along the diagonal from (i, j) to (i + 1, j + 1) and linear in each
// triangle. Any finer grid whose spacing divides the cell and whose diagonals run the same way lies exactly on it,
// which is what lets the renderer tessellate the near field more finely without changing the geometry.
#include <cstdint>
#include <functional>
#include <vector>

#include <Eigen/Core>

#include "common/result.hpp"
#include "tools/synth/synth_params.hpp"

namespace kuupvo::synth {

class Terrain {
public:
    /// A point the generator must not put a boulder on (x, y, clearance radius [m]): where the rover drives.
    using KeepClear = std::function<bool(double x, double y, double radius)>;

    static Result<Terrain> generate(const TerrainParams& params, const LightingParams& lighting, std::uint64_t seed,
                                    const KeepClear& keep_clear);

    double cell() const { return cell_; }
    /// Half the side of the square the terrain covers [m].
    double half_extent() const { return cell_ * half_; }
    bool contains(double x, double y) const;

    /// Height of the surface [m] at (x, y); clamped to the border outside.
    double height(double x, double y) const;
    /// Unit normal, interpolated smoothly between the grid points (for shading).
    Eigen::Vector3d normal(double x, double y) const;
    /// Fraction of the sun's disc seen from the surface at (x, y), 0 in a cast shadow, 1 in full sun.
    float sun_visibility(double x, double y) const;

    /// Height at the point (ix, iy) * cell * 2^level of a low-pass pyramid (level 0 is the grid itself).
    float pyramid_height(int level, long ix, long iy) const;
    static constexpr int kPyramidLevels = 7;

private:
    Terrain() = default;
    float grid(long ix, long iy) const;  ///< clamped grid height at indices from the corner
    void compute_gradients();
    void compute_sun_visibility(const LightingParams& lighting);
    void build_pyramid();

    double cell_ = 0.05;
    long half_ = 0;  ///< grid points from the centre to an edge; a multiple of 2^(kPyramidLevels-1)
    long size_ = 0;  ///< grid points per side, 2 half + 1
    std::vector<float> heights_;
    std::vector<std::int16_t> slope_x_, slope_y_;  ///< dh/dx, dh/dy scaled by kSlopeScale
    std::vector<std::uint8_t> sun_;                ///< sun visibility scaled to 0..255
    std::vector<std::vector<float>> pyramid_;      ///< levels 1.. of the low-pass pyramid
    static constexpr float kSlopeScale = 4096.0f;
};

}  // namespace kuupvo::synth
