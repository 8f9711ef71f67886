#pragma once
// What kuupvo-calibrate writes beside the camera block: how much of the image the board covered (a heat map; for
// a 160 degree lens the rim matters most, as that is where the distortion is largest and least constrained), a
// readable report, and an undistorted sample image to look at.
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "common/result.hpp"
#include "tools/calibrate/calibration.hpp"

namespace kuupvo::calibrate {

struct Coverage {
    cv::Mat views_per_pixel;    ///< CV_16UC1: in how many views the board's outline covered each pixel
    double image_fraction = 0;  ///< share of the image's pixels covered by at least one view
    double rim_fraction = 0;    ///< the same share of the rim: pixels in the outer third towards every edge
};

/// The coverage of the views that went into a calibration.
Coverage board_coverage(const std::vector<BoardView>& views, cv::Size image_size);

/// The heat map as a colour image: views per pixel from dark blue (none) to red (most), corners as dots, the rim's
/// inner edge outlined.
cv::Mat coverage_heat_map(const Coverage& coverage, const std::vector<BoardView>& views);

struct CalibrationInputs {
    std::string path;                   ///< the folder or video
    std::string board;                  ///< the board's description
    int images = 0;                     ///< images looked at
    std::vector<std::string> skipped;   ///< files that could not be read
    std::vector<std::string> no_board;  ///< images without the board
};

/// The report as plain text: the lens, RMS, every view's error, the outliers dropped, the coverage and advice
/// when it is thin.
std::string report_text(const Calibration& calibration, const Coverage& coverage, const CalibrationInputs& inputs);

/// The camera block: {"camera": {...}}, as config/*.json and `kuupvod --config` take it.
std::string camera_block(const CameraCalibration& camera);

/// Writes camera.json, report.txt, coverage.png and undistorted.png (the sample image seen through a pinhole of
/// `undistort_fov_deg` horizontal field of view, 0 for the camera's own focal length) into `folder`.
Status write_outputs(const std::string& folder, const Calibration& calibration, const Coverage& coverage,
                     const std::vector<BoardView>& views, const CalibrationInputs& inputs, const cv::Mat& sample,
                     double undistort_fov_deg);

}  // namespace kuupvo::calibrate
