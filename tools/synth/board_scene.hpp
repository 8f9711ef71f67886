#pragma once
// Views of a calibration board (scene "board"): the printed pattern held at random poses in front of the camera,
// rendered through the camera's lens model, for checking kuupvo-calibrate against a lens that is known exactly.
// The output folder:
//   image_0/%06d.png   8-bit grey views, one per frame
//   camera.json        {"camera": {...}}, the calibration the views were rendered with
//   board_poses.txt    per view, the top 3x4 of T_c_p row-major (12 numbers): the print's frame in the camera
//   params.json        these parameters, to render the same views again
// The print's frame: origin at the outer corner of its top-left texel (the white margin included), x to the right
// and y down along the print, z into it; metres.
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

#include "common/pose.hpp"
#include "common/result.hpp"
#include "tools/synth/sensor.hpp"
#include "tools/synth/sequence.hpp"
#include "tools/synth/synth_params.hpp"
#include "vo/calibration/calibration_board.hpp"
#include "vo/camera/camera_model.hpp"

namespace kuupvo::synth {

class BoardScene {
public:
    /// Builds the board and the camera and places the board for every view; an error when a pose that satisfies
    /// the parameters cannot be found (the board too large to fit the image whole, say).
    static Result<std::unique_ptr<BoardScene>> create(const SynthParams& params);

    int views() const { return static_cast<int>(poses_.size()); }
    /// T_c_p of a view: maps the print's frame into the camera frame.
    const Pose& pattern_pose(int view) const { return poses_[static_cast<std::size_t>(view)]; }
    /// The 8-bit grey image of a view.
    cv::Mat render(int view) const;
    /// Every inner corner of the board's squares in the print's frame [m]: where the detector's corners truly are.
    std::vector<Eigen::Vector3d> inner_corners_in_print() const;

    const vo::CameraModel& camera() const { return camera_; }
    const vo::CalibrationBoard& board() const { return board_; }
    const SynthParams& params() const { return params_; }

private:
    BoardScene(const SynthParams& params, vo::CameraModel camera, vo::CalibrationBoard board);
    Status place_views();
    bool fits(const Pose& T_c_p) const;
    cv::Mat render_radiance(const Pose& T_c_p) const;

    SynthParams params_;
    vo::CameraModel camera_;
    vo::CalibrationBoard board_;
    vo::BoardImage print_;
    std::vector<Eigen::Vector3f> bearings_;
    SensorEncoder sensor_;
    cv::Mat backdrop_;  ///< the wall behind the board as the lens sees it, black outside its field of view
    std::vector<Pose> poses_;
};

/// Renders every view into `folder` (created if needed; existing files of the layout are overwritten).
Status write_board_views(const BoardScene& scene, const std::string& folder, const Progress& progress = {});

}  // namespace kuupvo::synth
