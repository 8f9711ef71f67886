#pragma once
// Regolith albedo as a function of the ground position: noise at a dozen octaves from metres down to millimetres
// plus sharp-edged pebbles at three sizes, so that corners and blobs exist at every image scale and distance.
// Octaves finer than the pixel's footprint on the ground fade out, which keeps far ground free of aliasing.
#include <array>
#include <cstdint>
#include <vector>

namespace kuupvo::synth {

class RegolithTexture {
public:
    RegolithTexture(std::uint64_t seed, double contrast);

    /// Albedo in (0, 1) at ground point (x, y) [m] seen with a pixel footprint of `footprint_m`.
    float albedo(double x, double y, double footprint_m) const;

private:
    struct Layer {
        double inverse_texel;  ///< tile texels per metre
        double cos_a, sin_a;   ///< rotation, so the tiles of different layers never line up
        double offset_u, offset_v;
        double wavelength_m;
        float amplitude;
    };
    /// Bilinear, wrapping lookup in one of the tiles; zero mean, unit deviation.
    static float lookup(const std::vector<float>& tile, double u, double v);

    static constexpr int kTileBits = 8;
    static constexpr int kTileSize = 1 << kTileBits;
    std::vector<float> tile_;         ///< smoothed noise, features about kTexelsPerWavelength texels across
    std::vector<float> octave_pair_;  ///< two octaves in one: noise plus noise at twice the frequency
    std::vector<Layer> octaves_;      ///< pairs of octaves, coarse to fine; wavelength_m is the finer one's
    std::vector<Layer> pebbles_;      ///< coarse to fine
    double contrast_;
};

}  // namespace kuupvo::synth
