#include "tools/synth/terrain.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "tools/synth/random.hpp"

namespace kuupvo::synth {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Random streams, one per part of the scene (Rng's stream argument).
enum Stream : std::uint64_t { undulation_stream = 1, crater_stream = 2, boulder_stream = 3 };

double quintic(double t) { return t * t * t * (t * (t * 6 - 15) + 10); }

/// Smooth 2-D value noise in [-1, 1] over a square of side 2 * half_extent, with features one wavelength across:
/// random values on a lattice of that spacing, blended with a quintic fade.
class ValueNoise {
public:
    ValueNoise(double wavelength, double half_extent, Rng& rng) : wavelength_(wavelength), half_extent_(half_extent) {
        side_ = static_cast<long>(std::ceil(2 * half_extent / wavelength)) + 2;
        lattice_.resize(static_cast<std::size_t>(side_ * side_));
        for (double& v : lattice_) v = rng.uniform(-1, 1);
    }
    double operator()(double x, double y) const {
        const double gx = (x + half_extent_) / wavelength_, gy = (y + half_extent_) / wavelength_;
        const long ix = std::clamp(static_cast<long>(gx), 0L, side_ - 2),
                   iy = std::clamp(static_cast<long>(gy), 0L, side_ - 2);
        const double tx = quintic(std::clamp(gx - ix, 0.0, 1.0)), ty = quintic(std::clamp(gy - iy, 0.0, 1.0));
        const double* row0 = &lattice_[static_cast<std::size_t>(iy * side_ + ix)];
        const double* row1 = row0 + side_;
        return (row0[0] + (row0[1] - row0[0]) * tx) * (1 - ty) + (row1[0] + (row1[1] - row1[0]) * tx) * ty;
    }

private:
    double wavelength_, half_extent_;
    long side_;
    std::vector<double> lattice_;
};

}  // namespace

Result<Terrain> Terrain::generate(const TerrainParams& params, const LightingParams& lighting, std::uint64_t seed,
                                  const KeepClear& keep_clear) {
    Terrain t;
    t.cell_ = params.cell_m;
    const long align = 1L << (kPyramidLevels - 1);
    const long wanted_half = static_cast<long>(std::ceil(params.size_m / (2 * params.cell_m)));
    t.half_ = (wanted_half + align - 1) / align * align;
    t.size_ = 2 * t.half_ + 1;
    if (t.size_ > 16385 + 2 * align)
        return make_error("terrain: " + std::to_string(t.size_) + " grid points per side is too many");
    const long n = t.size_;
    const double g = t.cell_;
    t.heights_.assign(static_cast<std::size_t>(n * n), 0.0f);
    std::vector<double> h(static_cast<std::size_t>(n * n), 0.0);
    auto world = [&](long i) { return static_cast<double>(i - t.half_) * g; };

    // Undulation: four octaves of value noise, each half the wavelength and 0.4 times the amplitude of the last.
    {
        Rng rng(seed, undulation_stream);
        std::vector<ValueNoise> octaves;
        std::vector<double> amplitudes;
        double amplitude = params.undulation_amplitude_m, wavelength = params.undulation_wavelength_m;
        for (int octave = 0; octave < 4; ++octave, amplitude *= 0.4, wavelength *= 0.5) {
            octaves.emplace_back(wavelength, t.half_extent(), rng);
            amplitudes.push_back(amplitude);
        }
        for (long iy = 0; iy < n; ++iy) {
            for (long ix = 0; ix < n; ++ix) {
                double sum = 0;
                for (std::size_t o = 0; o < octaves.size(); ++o)
                    sum += amplitudes[o] * octaves[o](world(ix), world(iy));
                h[static_cast<std::size_t>(iy * n + ix)] = sum;
            }
        }
    }

    const double area_100m2 = (2 * t.half_extent()) * (2 * t.half_extent()) / 100.0;

    // Craters: cumulative size distribution N(>r) ~ r^-2 between the two radii. Profile over rho = d / R: a
    // parabolic bowl of depth ~0.2 R up to a raised rim at rho = 1, ejecta falling off as rho^-3 out to 2.5 R.
    // Older craters are shallower (freshness).
    {
        Rng rng(seed, crater_stream);
        const long count = std::lround(params.craters_per_100m2 * area_100m2);
        const double ratio2 = std::pow(params.crater_min_radius_m / params.crater_max_radius_m, 2);
        constexpr double kOuter = 2.5;
        const double outer_floor = std::pow(kOuter, -3.0);
        for (long c = 0; c < count; ++c) {
            const double cx = rng.uniform(-t.half_extent(), t.half_extent());
            const double cy = rng.uniform(-t.half_extent(), t.half_extent());
            const double radius = params.crater_min_radius_m / std::sqrt(1.0 - rng.uniform() * (1.0 - ratio2));
            const double freshness = rng.uniform(0.25, 1.0);
            const double depth = radius * rng.uniform(0.12, 0.22) * freshness;
            const double rim = radius * rng.uniform(0.03, 0.06) * freshness;
            const double reach = kOuter * radius;
            const long x0 = std::max(0L, static_cast<long>(std::floor((cx - reach) / g)) + t.half_);
            const long x1 = std::min(n - 1, static_cast<long>(std::ceil((cx + reach) / g)) + t.half_);
            const long y0 = std::max(0L, static_cast<long>(std::floor((cy - reach) / g)) + t.half_);
            const long y1 = std::min(n - 1, static_cast<long>(std::ceil((cy + reach) / g)) + t.half_);
            for (long iy = y0; iy <= y1; ++iy) {
                for (long ix = x0; ix <= x1; ++ix) {
                    const double dx = world(ix) - cx, dy = world(iy) - cy;
                    const double rho = std::sqrt(dx * dx + dy * dy) / radius;
                    if (rho >= kOuter) continue;
                    const double dz = rho <= 1.0 ? rim - (rim + depth) * (1.0 - rho * rho)
                                                 : rim * (std::pow(rho, -3.0) - outer_floor) / (1.0 - outer_floor);
                    h[static_cast<std::size_t>(iy * n + ix)] += dz;
                }
            }
        }
    }

    // Boulders: half-buried ellipsoids with a lumpy outline, most of them small, none on the rover's path.
    {
        Rng rng(seed, boulder_stream);
        const long count = std::lround(params.boulders_per_100m2 * area_100m2);
        for (long b = 0; b < count; ++b) {
            const double bx = rng.uniform(-t.half_extent(), t.half_extent());
            const double by = rng.uniform(-t.half_extent(), t.half_extent());
            const double u = rng.uniform();
            const double radius = params.boulder_max_radius_m * (0.2 + 0.8 * u * u * u);
            const double elongation = rng.uniform(0.6, 1.0);
            const double angle = rng.uniform(0, kPi);
            const double height = radius * rng.uniform(0.4, 0.8);
            const double lump_phase = rng.uniform(0, 2 * kPi);
            if (keep_clear && keep_clear(bx, by, radius)) continue;
            const double ca = std::cos(angle), sa = std::sin(angle);
            const long x0 = std::max(0L, static_cast<long>(std::floor((bx - radius) / g)) + t.half_);
            const long x1 = std::min(n - 1, static_cast<long>(std::ceil((bx + radius) / g)) + t.half_);
            const long y0 = std::max(0L, static_cast<long>(std::floor((by - radius) / g)) + t.half_);
            const long y1 = std::min(n - 1, static_cast<long>(std::ceil((by + radius) / g)) + t.half_);
            for (long iy = y0; iy <= y1; ++iy) {
                for (long ix = x0; ix <= x1; ++ix) {
                    const double dx = world(ix) - bx, dy = world(iy) - by;
                    const double along = (ca * dx + sa * dy) / radius;
                    const double across = (-sa * dx + ca * dy) / (radius * elongation);
                    const double lump = 1.0 + 0.15 * std::sin(3.0 * std::atan2(across, along) + lump_phase);
                    const double rho2 = (along * along + across * across) / (lump * lump);
                    if (rho2 >= 1.0) continue;
                    h[static_cast<std::size_t>(iy * n + ix)] += height * std::sqrt(1.0 - rho2);
                }
            }
        }
    }

    std::transform(h.begin(), h.end(), t.heights_.begin(), [](double v) { return static_cast<float>(v); });
    t.compute_gradients();
    t.compute_sun_visibility(lighting);
    t.build_pyramid();
    return t;
}

bool Terrain::contains(double x, double y) const {
    return std::abs(x) <= half_extent() && std::abs(y) <= half_extent();
}

float Terrain::grid(long ix, long iy) const {
    ix = std::clamp(ix, 0L, size_ - 1);
    iy = std::clamp(iy, 0L, size_ - 1);
    return heights_[static_cast<std::size_t>(iy * size_ + ix)];
}

double Terrain::height(double x, double y) const {
    const double gx = x / cell_ + static_cast<double>(half_), gy = y / cell_ + static_cast<double>(half_);
    const double fx0 = std::floor(gx), fy0 = std::floor(gy);
    const long ix = static_cast<long>(fx0), iy = static_cast<long>(fy0);
    const double fx = gx - fx0, fy = gy - fy0;
    const double h00 = grid(ix, iy), h11 = grid(ix + 1, iy + 1);
    if (fx >= fy) {
        const double h10 = grid(ix + 1, iy);
        return h00 + fx * (h10 - h00) + fy * (h11 - h10);
    }
    const double h01 = grid(ix, iy + 1);
    return h00 + fy * (h01 - h00) + fx * (h11 - h01);
}

void Terrain::compute_gradients() {
    slope_x_.assign(heights_.size(), 0);
    slope_y_.assign(heights_.size(), 0);
    const float scale = kSlopeScale / static_cast<float>(2 * cell_);
    auto quantise = [](float v) { return static_cast<std::int16_t>(std::lround(std::clamp(v, -32767.0f, 32767.0f))); };
    for (long iy = 0; iy < size_; ++iy) {
        for (long ix = 0; ix < size_; ++ix) {
            const std::size_t k = static_cast<std::size_t>(iy * size_ + ix);
            slope_x_[k] = quantise((grid(ix + 1, iy) - grid(ix - 1, iy)) * scale);
            slope_y_[k] = quantise((grid(ix, iy + 1) - grid(ix, iy - 1)) * scale);
        }
    }
}

Eigen::Vector3d Terrain::normal(double x, double y) const {
    const double gx = std::clamp(x / cell_ + static_cast<double>(half_), 0.0, static_cast<double>(size_ - 1));
    const double gy = std::clamp(y / cell_ + static_cast<double>(half_), 0.0, static_cast<double>(size_ - 1));
    const long ix = std::min(static_cast<long>(gx), size_ - 2), iy = std::min(static_cast<long>(gy), size_ - 2);
    const double fx = gx - static_cast<double>(ix), fy = gy - static_cast<double>(iy);
    const std::size_t k = static_cast<std::size_t>(iy * size_ + ix), s = static_cast<std::size_t>(size_);
    const float wx = static_cast<float>(fx), wy = static_cast<float>(fy);
    auto bilinear = [&](const std::vector<std::int16_t>& v) {
        return ((v[k] * (1 - wx) + v[k + 1] * wx) * (1 - wy) + (v[k + s] * (1 - wx) + v[k + s + 1] * wx) * wy) *
               (1.0f / kSlopeScale);
    };
    const float nx = -bilinear(slope_x_), ny = -bilinear(slope_y_);
    const float scale = 1.0f / std::sqrt(nx * nx + ny * ny + 1.0f);
    return Eigen::Vector3d(nx * scale, ny * scale, scale);
}

float Terrain::sun_visibility(double x, double y) const {
    if (sun_.empty()) return 1.0f;
    const double gx = std::clamp(x / cell_ + static_cast<double>(half_), 0.0, static_cast<double>(size_ - 1));
    const double gy = std::clamp(y / cell_ + static_cast<double>(half_), 0.0, static_cast<double>(size_ - 1));
    const long ix = std::min(static_cast<long>(gx), size_ - 2), iy = std::min(static_cast<long>(gy), size_ - 2);
    const float fx = static_cast<float>(gx - static_cast<double>(ix)),
                fy = static_cast<float>(gy - static_cast<double>(iy));
    const std::size_t k = static_cast<std::size_t>(iy * size_ + ix), s = static_cast<std::size_t>(size_);
    const float v =
        (sun_[k] * (1 - fx) + sun_[k + 1] * fx) * (1 - fy) + (sun_[k + s] * (1 - fx) + sun_[k + s + 1] * fx) * fy;
    return v * (1.0f / 255.0f);
}

// Cast shadows by one sweep away from the sun: the height a sun ray must clear at a grid point is the larger of
// the point's own height and the clearance one step towards the sun, lowered by the ray's drop over that step.
// Steps go one column (or row) at a time along the sun's major axis, interpolating across the minor one.
void Terrain::compute_sun_visibility(const LightingParams& lighting) {
    if (lighting.mode != LightingMode::sun) return;
    const double elevation = lighting.sun_elevation_deg * kPi / 180.0;
    const double azimuth = lighting.sun_azimuth_deg * kPi / 180.0;
    const double sx = std::cos(azimuth), sy = std::sin(azimuth);
    const bool along_x = std::abs(sx) >= std::abs(sy);
    const double major = along_x ? sx : sy, minor = along_x ? sy : sx;
    const double step_m = cell_ / std::abs(major);
    const double drop = step_m * std::tan(elevation);
    const double minor_offset = minor / std::abs(major);  // grid points along the minor axis per major step
    const int direction = major > 0 ? 1 : -1;             // the sun lies towards increasing major index

    std::vector<float> clearance(heights_.size());
    auto index = [&](long major_i, long minor_i) {
        return static_cast<std::size_t>(along_x ? minor_i * size_ + major_i : major_i * size_ + minor_i);
    };
    for (long step = 0; step < size_; ++step) {
        const long m = direction > 0 ? size_ - 1 - step : step;
        const long previous = m + direction;
        for (long k = 0; k < size_; ++k) {
            const float own = heights_[index(m, k)];
            float value = own;
            if (previous >= 0 && previous < size_) {
                const double pos = static_cast<double>(k) + minor_offset;
                const double fl = std::floor(pos);
                const long k0 = static_cast<long>(fl);
                const double f = pos - fl;
                if (k0 >= 0 && k0 + 1 < size_) {
                    const double c = clearance[index(previous, k0)] * (1 - f) + clearance[index(previous, k0 + 1)] * f;
                    value = std::max(own, static_cast<float>(c - drop));
                }
            }
            clearance[index(m, k)] = value;
        }
    }
    // The sun's disc is half a degree across: a point is fully lit once the ray clears its height by the disc's
    // spread over a cell, which softens shadow edges to about one cell.
    const double softness = 2 * drop + 1e-3;
    sun_.resize(heights_.size());
    for (std::size_t k = 0; k < heights_.size(); ++k) {
        const double below = clearance[k] - heights_[k];
        const double visible = std::clamp(1.0 - below / softness, 0.0, 1.0);
        sun_[k] = static_cast<std::uint8_t>(std::lround(visible * 255.0));
    }
}

void Terrain::build_pyramid() {
    pyramid_.clear();
    pyramid_.reserve(kPyramidLevels - 1);  // `finer` points into it
    const std::vector<float>* finer = &heights_;
    long finer_half = half_;
    for (int level = 1; level < kPyramidLevels; ++level) {
        const long half = finer_half / 2, n = 2 * half + 1, fn = 2 * finer_half + 1;
        std::vector<float> coarse(static_cast<std::size_t>(n * n));
        auto at = [&](long x, long y) {
            x = std::clamp(x, 0L, fn - 1);
            y = std::clamp(y, 0L, fn - 1);
            return (*finer)[static_cast<std::size_t>(y * fn + x)];
        };
        for (long iy = 0; iy < n; ++iy) {
            for (long ix = 0; ix < n; ++ix) {
                float sum = 0;
                for (int dy = -1; dy <= 1; ++dy)
                    for (int dx = -1; dx <= 1; ++dx)
                        sum +=
                            at(2 * ix + dx, 2 * iy + dy) * static_cast<float>((2 - std::abs(dx)) * (2 - std::abs(dy)));
                coarse[static_cast<std::size_t>(iy * n + ix)] = sum / 16.0f;
            }
        }
        pyramid_.push_back(std::move(coarse));
        finer = &pyramid_.back();
        finer_half = half;
    }
}

float Terrain::pyramid_height(int level, long ix, long iy) const {
    if (level <= 0) return grid(ix + half_, iy + half_);
    const int stored = std::min(level, kPyramidLevels - 1);
    const long factor = 1L << (level - stored);
    const long half = half_ >> stored, n = 2 * half + 1;
    const long x = std::clamp(ix * factor + half, 0L, n - 1), y = std::clamp(iy * factor + half, 0L, n - 1);
    return pyramid_[static_cast<std::size_t>(stored - 1)][static_cast<std::size_t>(y * n + x)];
}

}  // namespace kuupvo::synth
