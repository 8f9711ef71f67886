#include "tools/synth/regolith_texture.hpp"

#include <algorithm>
#include <cmath>

#include "tools/synth/random.hpp"

namespace kuupvo::synth {
namespace {

constexpr std::uint64_t kTextureStream = 5;
constexpr double kTexelsPerWavelength = 16;

/// Circular box blur of one row or column (radius 2), three passes of which approximate a Gaussian.
void box_blur(std::vector<float>& data, int size, bool rows) {
    std::vector<float> line(static_cast<std::size_t>(size));
    for (int a = 0; a < size; ++a) {
        auto at = [&](int b) -> float& {
            const int w = (b % size + size) % size;
            return rows ? data[static_cast<std::size_t>(a * size + w)] : data[static_cast<std::size_t>(w * size + a)];
        };
        for (int b = 0; b < size; ++b)
            line[static_cast<std::size_t>(b)] = (at(b - 2) + at(b - 1) + at(b) + at(b + 1) + at(b + 2)) / 5.0f;
        for (int b = 0; b < size; ++b) at(b) = line[static_cast<std::size_t>(b)];
    }
}

void normalise(std::vector<float>& tile) {
    double sum = 0, sum2 = 0;
    for (float v : tile) sum += v, sum2 += static_cast<double>(v) * v;
    const double mean = sum / static_cast<double>(tile.size());
    const double deviation = std::sqrt(sum2 / static_cast<double>(tile.size()) - mean * mean);
    for (float& v : tile) v = static_cast<float>((v - mean) / deviation);
}

std::vector<float> smoothed_noise(Rng& rng, int size) {
    std::vector<float> tile(static_cast<std::size_t>(size * size));
    for (float& v : tile) v = static_cast<float>(rng.uniform() - 0.5);
    for (int pass = 0; pass < 3; ++pass) {
        box_blur(tile, size, true);
        box_blur(tile, size, false);
    }
    normalise(tile);
    return tile;
}

}  // namespace

RegolithTexture::RegolithTexture(std::uint64_t seed, double contrast) : contrast_(contrast) {
    Rng rng(seed, kTextureStream);
    tile_ = smoothed_noise(rng, kTileSize);
    // Two octaves per lookup halve the cost of the texture. The finer one is a second noise tile read at every
    // other texel, which keeps the pair periodic over the tile.
    const std::vector<float> finer = smoothed_noise(rng, kTileSize);
    octave_pair_.resize(tile_.size());
    constexpr float kFinerAmplitude = 0.88f;
    for (int v = 0; v < kTileSize; ++v)
        for (int u = 0; u < kTileSize; ++u)
            octave_pair_[static_cast<std::size_t>(v * kTileSize + u)] =
                tile_[static_cast<std::size_t>(v * kTileSize + u)] +
                kFinerAmplitude *
                    finer[static_cast<std::size_t>(((2 * v) % kTileSize) * kTileSize + (2 * u) % kTileSize)];
    normalise(octave_pair_);
    const float pair_amplitude = std::sqrt(1.0f + kFinerAmplitude * kFinerAmplitude);

    auto layer = [&](double wavelength, float amplitude) {  // the tile's wavelength and amplitude
        const double angle = rng.uniform(0, 6.283185307179586);
        return Layer{kTexelsPerWavelength / wavelength, std::cos(angle), std::sin(angle), rng.uniform(0, kTileSize),
                     rng.uniform(0, kTileSize),         wavelength,      amplitude};
    };
    // Each octave halves the wavelength; the amplitudes fall slowly, so fine detail stays visible up close.
    float amplitude = 0.2f * pair_amplitude;
    for (double wavelength = 3.2; wavelength > 2.5e-3; wavelength *= 0.25) {
        Layer pair = layer(wavelength, amplitude);
        pair.wavelength_m = 0.5 * wavelength;  // the pair fades out with its finer octave
        octaves_.push_back(pair);
        amplitude *= 0.92f * 0.92f;
    }
    for (double wavelength : {0.3, 0.09, 0.03}) pebbles_.push_back(layer(wavelength, 1.0f));
}

float RegolithTexture::lookup(const std::vector<float>& tile, double u, double v) {
    // Shifted by a multiple of the tile so truncation is the floor for any coordinate the terrain can have.
    constexpr double kShift = 1 << 24;
    u += kShift;
    v += kShift;
    const long lu = static_cast<long>(u), lv = static_cast<long>(v);
    const float tu = static_cast<float>(u - static_cast<double>(lu)),
                tv = static_cast<float>(v - static_cast<double>(lv));
    constexpr long mask = kTileSize - 1;
    const long iu = lu & mask, iv = lv & mask;
    const long iu1 = (iu + 1) & mask, iv1 = (iv + 1) & mask;
    const float* row0 = &tile[static_cast<std::size_t>(iv << kTileBits)];
    const float* row1 = &tile[static_cast<std::size_t>(iv1 << kTileBits)];
    const float top = row0[iu] + (row0[iu1] - row0[iu]) * tu;
    const float bottom = row1[iu] + (row1[iu1] - row1[iu]) * tu;
    return top + (bottom - top) * tv;
}

float RegolithTexture::albedo(double x, double y, double footprint_m) const {
    // A layer is fully present when its wavelength spans 8 footprints, and gone below 4.
    const double per_footprint = 1.0 / (4 * footprint_m);
    auto weight = [&](const Layer& l) {
        return static_cast<float>(std::clamp(l.wavelength_m * per_footprint - 1.0, 0.0, 1.0));
    };
    auto sample = [&](const std::vector<float>& tile, const Layer& l) {
        const double u = (l.cos_a * x - l.sin_a * y) * l.inverse_texel + l.offset_u;
        const double v = (l.sin_a * x + l.cos_a * y) * l.inverse_texel + l.offset_v;
        return lookup(tile, u, v);
    };
    float sum = 0;
    for (const Layer& l : octaves_) {
        const float w = weight(l);
        if (w <= 0) break;
        sum += w * l.amplitude * sample(octave_pair_, l);
    }
    // Pebbles: the tails of the noise, with edges a tenth of the wavelength wide; bright and dark ones.
    float pebble = 0;
    for (const Layer& l : pebbles_) {
        const float w = weight(l);
        if (w <= 0) break;
        const float n = sample(tile_, l);
        pebble +=
            w * (std::clamp((n - 2.0f) * 5.0f, 0.0f, 1.0f) * 0.5f - std::clamp((-n - 2.1f) * 5.0f, 0.0f, 1.0f) * 0.4f);
    }
    const float a = 0.5f * (1.0f + static_cast<float>(contrast_) * (sum + pebble));
    return std::clamp(a, 0.02f, 1.0f);
}

}  // namespace kuupvo::synth
