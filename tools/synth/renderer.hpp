#pragma once
// Renders the terrain through a camera model. The ground is tessellated as nested square rings around the camera
// (each ring twice as coarse as the one inside it, so triangles stay about the same size on screen), the ring
// vertices are projected with the camera model itself, and the triangles are rasterised with a z-buffer. Each
// pixel then intersects its own ray (the camera model's unprojection) with its triangle's plane, so the ground
// point of every pixel is exact for that plane and projects back onto the pixel, whatever the lens.
#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "common/pose.hpp"
#include "common/result.hpp"
#include "tools/synth/regolith_texture.hpp"
#include "tools/synth/synth_params.hpp"
#include "tools/synth/terrain.hpp"
#include "vo/camera/camera_model.hpp"

namespace kuupvo::synth {

class Renderer {
public:
    Renderer(const vo::CameraModel& camera, const Terrain& terrain, const RegolithTexture& texture,
             const LightingParams& lighting);

    /// Scene radiance (CV_32FC1, about 0..1, black sky) seen by a camera at T_w_c. With `ground_points`, also the
    /// world point of each pixel (row-major; NaN where there is no ground).
    void render(const Pose& T_w_c, cv::Mat& radiance, std::vector<Eigen::Vector3d>* ground_points = nullptr);

private:
    struct Vertex {
        float u, v;   ///< pixel position
        float depth;  ///< distance from the camera [m], biased per ring so finer rings win overlaps
        bool valid;   ///< projected inside the model's field of view
    };
    struct Plane {
        Eigen::Vector3d normal;  ///< unit, world frame, pointing up out of the ground
        double offset;           ///< normal . (point - camera centre) for any point of the plane
        float depth_hint;        ///< mean vertex distance, for rays that graze the plane
    };

    void draw_ring(int ring, const Pose& T_w_c);
    void rasterise(const Vertex& a, const Vertex& b, const Vertex& c, std::int32_t plane_index);
    void shade(const Pose& T_w_c, cv::Mat& radiance, std::vector<Eigen::Vector3d>* ground_points);

    vo::CameraModel camera_;
    const Terrain& terrain_;
    const RegolithTexture& texture_;
    LightingParams lighting_;
    Eigen::Vector3d to_sun_;
    double sun_gain_;
    int width_, height_;
    double pixel_angle_;                     ///< angle one pixel spans near the image centre [rad]
    std::vector<Eigen::Vector3f> bearings_;  ///< unit ray of each pixel in the camera frame; NaN outside the lens
    double finest_spacing_;                  ///< vertex spacing of the innermost ring [m]
    int ring_half_cells_;                    ///< cells from a ring's centre to its outer edge
    double cos_visible_angle_;               ///< vertices farther off axis than this angle are not projected
    int rings_;

    // Per-frame scratch, kept to avoid allocating per frame.
    std::vector<float> depth_;
    std::vector<std::int32_t> owner_;  ///< plane index per pixel, -1 for sky
    std::vector<Plane> planes_;
    std::vector<Vertex> vertices_;
    std::vector<Eigen::Vector3d> vertex_world_;
};

}  // namespace kuupvo::synth
