#include "tools/synth/renderer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "tools/synth/pixel_rays.hpp"

namespace kuupvo::synth {
namespace {

constexpr double kPi = 3.14159265358979323846;
/// Size on screen of a ring's largest cells [px]: small enough that the lens's bending of triangle edges stays
/// well under a pixel, large enough to keep the vertex count down.
constexpr double kCellPixels = 16;
/// The innermost ring subdivides each terrain cell 2^kSubdivision times per side.
constexpr int kSubdivision = 2;
/// Relative depth added per ring, so that where two rings overlap the finer one is drawn.
constexpr float kRingDepthBias = 2e-3f;
/// Brightness of flat ground in full sun, whatever the sun's elevation (the camera's exposure follows the light).
constexpr double kFlatGroundBrightness = 0.8;
constexpr float kNoGround = std::numeric_limits<float>::quiet_NaN();

}  // namespace

Renderer::Renderer(const vo::CameraModel& camera, const Terrain& terrain, const RegolithTexture& texture,
                   const LightingParams& lighting)
    : camera_(camera), terrain_(terrain), texture_(texture), lighting_(lighting) {
    width_ = camera.width();
    height_ = camera.height();
    const double elevation = lighting.sun_elevation_deg * kPi / 180.0, azimuth = lighting.sun_azimuth_deg * kPi / 180.0;
    to_sun_ = Eigen::Vector3d(std::cos(elevation) * std::cos(azimuth), std::cos(elevation) * std::sin(azimuth),
                              std::sin(elevation));
    sun_gain_ = kFlatGroundBrightness / std::max(std::sin(elevation), std::sin(5 * kPi / 180.0));
    pixel_angle_ = 1.0 / std::max(camera.calibration().fx, camera.calibration().fy);

    bearings_ = pixel_bearings(camera);
    // A ring's cells at its inner edge, half its half-width away, span about 2 / ring_half_cells_ radians.
    const double focal = std::max(camera.calibration().fx, camera.calibration().fy);
    ring_half_cells_ = 2 * std::clamp(static_cast<int>(std::lround(focal / kCellPixels)), 8, 48);
    // Vertices farther off axis than the image's border, plus two cells, cannot touch the image.
    double border_angle = 0;
    for (int v = 0; v < height_; ++v) {
        for (int u = 0; u < width_; ++u) {
            if (v != 0 && v != height_ - 1 && u != 0 && u != width_ - 1) continue;
            const Eigen::Vector3f& b = bearings_[static_cast<std::size_t>(v) * width_ + u];
            if (!std::isnan(b.x()))
                border_angle = std::max(border_angle, std::acos(std::clamp(double(b.z()), -1.0, 1.0)));
        }
    }
    cos_visible_angle_ = std::cos(std::min(kPi, border_angle + 4.0 / ring_half_cells_));
    finest_spacing_ = terrain.cell() / (1 << kSubdivision);
    // Enough rings for the outermost to reach past the far corner of the terrain from anywhere on it.
    rings_ = 1;
    while (finest_spacing_ * (1 << (rings_ - 1)) * ring_half_cells_ < 2 * terrain.half_extent()) ++rings_;
    depth_.resize(bearings_.size());
    owner_.resize(bearings_.size());
    vertices_.resize(static_cast<std::size_t>(2 * ring_half_cells_ + 1) * (2 * ring_half_cells_ + 1));
    vertex_world_.resize(vertices_.size());
}

void Renderer::render(const Pose& T_w_c, cv::Mat& radiance, std::vector<Eigen::Vector3d>* ground_points) {
    std::fill(depth_.begin(), depth_.end(), std::numeric_limits<float>::infinity());
    std::fill(owner_.begin(), owner_.end(), -1);
    planes_.clear();
    for (int ring = 0; ring < rings_; ++ring) draw_ring(ring, T_w_c);
    shade(T_w_c, radiance, ground_points);
}

void Renderer::draw_ring(int ring, const Pose& T_w_c) {
    const double spacing = finest_spacing_ * (1 << ring);
    const int coarseness = ring - kSubdivision;  // pyramid level of the terrain for rings at least as coarse as it
    const Eigen::Vector3d centre = T_w_c.translation();
    // Ring centres snap to twice their spacing so the next ring's grid lines run along this ring's edges.
    auto snapped = [](double x, double step) { return std::round(x / step) * step; };
    const double cx = snapped(centre.x(), 2 * spacing), cy = snapped(centre.y(), 2 * spacing);
    const long ix0 = std::lround(cx / spacing) - ring_half_cells_, iy0 = std::lround(cy / spacing) - ring_half_cells_;
    const int n = 2 * ring_half_cells_ + 1;

    // The inner ring's square, shrunk by one cell of this ring: cells inside it are left to the inner ring.
    long hole_x0 = 1, hole_x1 = 0, hole_y0 = 1, hole_y1 = 0;  // empty for the innermost ring
    if (ring > 0) {
        const double inner = spacing / 2;
        const double icx = snapped(centre.x(), 2 * inner), icy = snapped(centre.y(), 2 * inner);
        hole_x0 = std::lround((icx - ring_half_cells_ * inner) / spacing) + 1 - ix0;
        hole_x1 = std::lround((icx + ring_half_cells_ * inner) / spacing) - 1 - ix0;
        hole_y0 = std::lround((icy - ring_half_cells_ * inner) / spacing) + 1 - iy0;
        hole_y1 = std::lround((icy + ring_half_cells_ * inner) / spacing) - 1 - iy0;
    }
    auto in_hole = [&](long i, long j) { return i >= hole_x0 && i + 1 <= hole_x1 && j >= hole_y0 && j + 1 <= hole_y1; };
    // A vertex that only hole cells touch.
    auto inside_hole = [&](long i, long j) { return i > hole_x0 && i < hole_x1 && j > hole_y0 && j < hole_y1; };

    const Eigen::Matrix3d r_c_w = T_w_c.rotation_matrix().transpose();
    const float bias = 1.0f + kRingDepthBias * static_cast<float>(ring);
    const double extent = terrain_.half_extent();
    std::vector<Eigen::Vector3d>& world = vertex_world_;
    for (int j = 0; j < n; ++j) {
        for (int i = 0; i < n; ++i) {
            const std::size_t k = static_cast<std::size_t>(j) * n + i;
            const long gx = ix0 + i, gy = iy0 + j;
            const double x = static_cast<double>(gx) * spacing, y = static_cast<double>(gy) * spacing;
            Vertex& vertex = vertices_[k];
            vertex.valid = false;
            if (std::abs(x) > extent || std::abs(y) > extent || inside_hole(i, j)) continue;
            const double z = coarseness < 0 ? terrain_.height(x, y) : terrain_.pyramid_height(coarseness, gx, gy);
            world[k] = Eigen::Vector3d(x, y, z);
            const Eigen::Vector3d p_c = r_c_w * (world[k] - centre);
            if (p_c.z() < cos_visible_angle_ * p_c.norm()) continue;
            const auto uv = camera_.project(p_c);
            if (!uv || std::abs(uv->x()) > 1e6 || std::abs(uv->y()) > 1e6) continue;
            vertex = Vertex{static_cast<float>(uv->x()), static_cast<float>(uv->y()),
                            static_cast<float>(p_c.norm()) * bias, true};
        }
    }
    for (int j = 0; j + 1 < n; ++j) {
        for (int i = 0; i + 1 < n; ++i) {
            if (in_hole(i, j)) continue;
            const std::size_t k00 = static_cast<std::size_t>(j) * n + i, k10 = k00 + 1, k01 = k00 + n, k11 = k01 + 1;
            // Both triangles share the diagonal 00-11, as the terrain's own triangulation does.
            const std::size_t triangles[2][3] = {{k00, k10, k11}, {k00, k11, k01}};
            for (const auto& t : triangles) {
                const Vertex &a = vertices_[t[0]], &b = vertices_[t[1]], &c = vertices_[t[2]];
                if (!a.valid || !b.valid || !c.valid) continue;
                // Triangles wound counter-clockwise seen from above appear clockwise (negative area) in the image
                // when they face the camera; the others are hidden behind ground that does.
                const double area =
                    (double(b.u) - a.u) * (double(c.v) - a.v) - (double(b.v) - a.v) * (double(c.u) - a.u);
                if (area >= 0) continue;
                const Eigen::Vector3d normal =
                    (world[t[1]] - world[t[0]]).cross(world[t[2]] - world[t[0]]).normalized();
                planes_.push_back(
                    Plane{normal, normal.dot(world[t[0]] - centre), (a.depth + b.depth + c.depth) / (3 * bias)});
                rasterise(a, b, c, static_cast<std::int32_t>(planes_.size() - 1));
            }
        }
    }
}

// Half-space rasterisation over the bounding box, pixel centres at integer coordinates; a pixel on a shared edge
// belongs to both triangles and the z-buffer picks one, so no gaps open between them.
void Renderer::rasterise(const Vertex& a, const Vertex& b, const Vertex& c, std::int32_t plane_index) {
    const double min_u = std::min({a.u, b.u, c.u}), max_u = std::max({a.u, b.u, c.u});
    const double min_v = std::min({a.v, b.v, c.v}), max_v = std::max({a.v, b.v, c.v});
    const int u0 = std::max(0, static_cast<int>(std::ceil(min_u))),
              u1 = std::min(width_ - 1, static_cast<int>(std::floor(max_u)));
    const int v0 = std::max(0, static_cast<int>(std::ceil(min_v))),
              v1 = std::min(height_ - 1, static_cast<int>(std::floor(max_v)));
    if (u0 > u1 || v0 > v1) return;
    // Edge functions, each negative inside for this winding: e(p) = (q - p0) x (p1 - p0).
    auto edge = [](const Vertex& p, const Vertex& q, double u, double v) {
        return (u - p.u) * (double(q.v) - p.v) - (v - p.v) * (double(q.u) - p.u);
    };
    const double area = edge(a, b, c.u, c.v);  // positive for the accepted winding
    if (!(area > 1e-12)) return;
    const double inverse_area = 1.0 / area;
    // e_bc weights a, e_ca weights b, e_ab weights c.
    const double dbc_du = double(c.v) - b.v, dca_du = double(a.v) - c.v, dab_du = double(b.v) - a.v;
    for (int v = v0; v <= v1; ++v) {
        double wa = edge(b, c, u0, v), wb = edge(c, a, u0, v), wc = edge(a, b, u0, v);
        std::size_t k = static_cast<std::size_t>(v) * width_ + u0;
        for (int u = u0; u <= u1; ++u, ++k, wa += dbc_du, wb += dca_du, wc += dab_du) {
            if (wa < 0 || wb < 0 || wc < 0) continue;
            const float depth = static_cast<float>((wa * a.depth + wb * b.depth + wc * c.depth) * inverse_area);
            if (depth < depth_[k]) {
                depth_[k] = depth;
                owner_[k] = plane_index;
            }
        }
    }
}

void Renderer::shade(const Pose& T_w_c, cv::Mat& radiance, std::vector<Eigen::Vector3d>* ground_points) {
    radiance.create(height_, width_, CV_32FC1);
    if (ground_points) ground_points->assign(bearings_.size(), Eigen::Vector3d::Constant(kNoGround));
    const Eigen::Matrix3d r_w_c = T_w_c.rotation_matrix();
    const Eigen::Vector3d centre = T_w_c.translation();
    const bool sun = lighting_.mode == LightingMode::sun;
    for (int v = 0; v < height_; ++v) {
        float* row = radiance.ptr<float>(v);
        for (int u = 0; u < width_; ++u) {
            const std::size_t k = static_cast<std::size_t>(v) * width_ + u;
            row[u] = 0.0f;
            const std::int32_t owner = owner_[k];
            if (owner < 0 || std::isnan(bearings_[k].x())) continue;
            const Plane& plane = planes_[static_cast<std::size_t>(owner)];
            const Eigen::Vector3d ray = r_w_c * bearings_[k].cast<double>();
            const double facing = plane.normal.dot(ray);
            // A ray that grazes or misses its plane (a pixel the rasteriser gave a silhouette triangle) takes the
            // triangle's distance instead.
            double distance = facing < -1e-4 ? plane.offset / facing : -1;
            if (!(distance > 0) || distance > 4.0 * plane.depth_hint) distance = plane.depth_hint;
            const Eigen::Vector3d point = centre + distance * ray;
            const double footprint = distance * pixel_angle_ / std::max(0.2, -facing);
            const double albedo = texture_.albedo(point.x(), point.y(), footprint);
            const Eigen::Vector3d normal = terrain_.normal(point.x(), point.y());
            double light;
            if (sun) {
                const double lambert = std::max(0.0, normal.dot(to_sun_));
                light = sun_gain_ * lambert * terrain_.sun_visibility(point.x(), point.y()) + lighting_.ambient;
            } else {
                // Many lamps high above: nearly even light, a little darker on steep slopes.
                light = 0.45 + 0.35 * normal.z() + lighting_.ambient;
            }
            row[u] = static_cast<float>(albedo * light);
            if (ground_points) (*ground_points)[k] = point;
        }
    }
}

}  // namespace kuupvo::synth
