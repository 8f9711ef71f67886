#pragma once
// Calibrating a camera from views of a board: OpenCV's solvers (cv::fisheye::calibrate for Kannala-Brandt,
// cv::calibrateCamera for pinhole radial-tangential), views with a large error dropped as outliers and the
// solve repeated, and every error measured through kuupvo's own camera model, so the numbers are those of the
// model the VO will run with.
#include <string>
#include <vector>

#include <opencv2/core/types.hpp>

#include "common/camera_calibration.hpp"
#include "common/result.hpp"
#include "vo/calibration/calibration_board.hpp"
#include "vo/camera/camera_model.hpp"

namespace kuupvo::calibrate {

/// One image in which the board was found.
struct BoardView {
    std::string name;  ///< the image's file name, or "frame N" of a video
    vo::BoardCorners corners;
};

struct CalibrationSettings {
    CameraModelType model = CameraModelType::kannala_brandt;
    bool estimate_k3 = false;       ///< pinhole_radtan: also estimate k3 (wide lenses); otherwise k3 = 0
    int min_views = 8;              ///< fewest views with the board a calibration is made from
    double outlier_factor = 3;      ///< a view whose RMS error is above this many times the median...
    double outlier_floor_px = 0.5;  ///< ...and above this many pixels is dropped and the solve repeated
};

struct ViewError {
    std::string name;
    double rms_px = 0;  ///< RMS reprojection error of the view's corners [px]
    int corners = 0;
};

struct Calibration {
    CameraCalibration camera;
    double rms_px = 0;            ///< RMS reprojection error over every corner of the views used [px]
    std::vector<ViewError> used;  ///< in the order given
    /// Outliers, with the error that made them one; infinite for a fisheye view left with too few corners within
    /// 85 degrees of the axis, where OpenCV's solver cannot start from.
    std::vector<ViewError> dropped;
};

/// Calibrates from the views (all of one image size). Errors: fewer views than settings.min_views (before or after
/// dropping outliers), a solver that fails, a result that is no valid lens over the image.
Result<Calibration> calibrate(const std::vector<BoardView>& views, cv::Size image_size,
                              const CalibrationSettings& settings);

struct HeldOutCheck {
    std::vector<double> view_rms_px;  ///< per view
    double rms_px = 0;                ///< over every corner of every view
};

/// The check on views a calibration has not seen: the board's pose in each view is fitted with the camera held
/// fixed (minimising the pixel error), and the remaining reprojection error measured.
Result<HeldOutCheck> held_out_errors(const vo::CameraModel& camera, const std::vector<vo::BoardCorners>& views);

}  // namespace kuupvo::calibrate
