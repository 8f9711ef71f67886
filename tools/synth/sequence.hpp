#pragma once
// A whole synthetic sequence: the scene built from the parameters, frames rendered through the sensor model, and
// the output folder that the replay source reads:
//   image_0/%06d.png     8-bit grey frames
//   times.txt            one timestamp [s] per frame
//   poses.txt            KITTI: 12 numbers per frame, the top 3x4 of T_w_c (camera to world), row-major
//   groundtruth.txt      TUM: t tx ty tz qx qy qz qw of T_w_c
//   camera.json          {"camera": {...}}, the calibration the images were rendered with
//   wheel_odometry.txt   per frame: timestamp and encoder distance (columns in its header line)
//   slip_episodes.txt    the true wheel-slip episodes: start and end [s] and slip ratio per line
//   params.json          these parameters, to render the same sequence again
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "common/camera_calibration.hpp"
#include "common/pose.hpp"
#include "common/result.hpp"
#include "tools/synth/drive.hpp"
#include "tools/synth/regolith_texture.hpp"
#include "tools/synth/renderer.hpp"
#include "tools/synth/sensor.hpp"
#include "tools/synth/synth_params.hpp"
#include "tools/synth/terrain.hpp"
#include "vo/camera/camera_model.hpp"

namespace kuupvo::synth {

/// The calibration of the ideal lens the parameters describe: square pixels, centred principal point, focal
/// length from the horizontal field of view (equidistant for Kannala-Brandt, tangent for pinhole).
CameraCalibration calibration_of(const CameraParams& camera);

class Sequence {
public:
    static Result<std::unique_ptr<Sequence>> create(const SynthParams& params);

    int frames() const { return params_.frames; }
    double time(int frame) const { return frame / params_.fps; }
    Pose camera_pose(double t) const { return drive_.camera_pose(t, terrain_, params_.camera); }
    /// The 8-bit grey image of a frame; with `ground_points`, the world point of each pixel at the frame's time.
    cv::Mat render(int frame, std::vector<Eigen::Vector3d>* ground_points = nullptr);
    const vo::CameraModel& camera() const { return camera_; }
    const SynthParams& params() const { return params_; }
    const Terrain& terrain() const { return terrain_; }
    /// Encoder distance [m] at each frame: the true path length with a scale bias, per-frame slip noise and,
    /// within the slip episodes, the wheels turning farther than the rover moves.
    std::vector<double> wheel_odometry() const;
    struct SlipEpisode {
        double start_s, end_s;
        double ratio;  ///< the rover moves (1 - ratio) times as far as the wheels report
    };
    /// The slip episodes, in time order: while the rover drives (never in an in-place turn), not in the first
    /// tenth of the drive (the VO initialises there), at least one episode length apart.
    const std::vector<SlipEpisode>& slip_episodes() const { return slip_episodes_; }

private:
    Sequence(const SynthParams& params, Drive drive, Terrain terrain, vo::CameraModel camera);
    void plan_slip_episodes();

    SynthParams params_;
    Drive drive_;
    Terrain terrain_;
    RegolithTexture texture_;
    vo::CameraModel camera_;
    Renderer renderer_;
    SensorEncoder sensor_;
    std::vector<SlipEpisode> slip_episodes_;
};

/// Called after each frame written: (frames done, frames in all).
using Progress = std::function<void(int, int)>;

/// Writes camera.json ({"camera": {...}}, the calibration rendered with) and params.json into `folder`.
Status write_camera_and_params(const std::filesystem::path& folder, const CameraCalibration& camera,
                               const SynthParams& params);

/// Writes `count` images, render(0) ... render(count - 1), as %06d.png into `folder` (created if needed).
Status write_images(const std::filesystem::path& folder, int count, const std::function<cv::Mat(int)>& render,
                    const Progress& progress);

/// Renders the sequence into `folder` (created if needed; existing files of the layout are overwritten).
Status write_sequence(Sequence& sequence, const std::string& folder, const Progress& progress = {});

}  // namespace kuupvo::synth
