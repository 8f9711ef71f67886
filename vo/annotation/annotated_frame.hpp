#pragma once
// The operator's view of one frame: the image the pipeline processed, in colour at a requested width, with every
// feature drawn in the colour of what became of it and its flow into this frame as a short line, above a text
// strip with the frame's result (state, inliers / features, the keyframe rule, resets, scale, slip, time).
// Pure: it reads the pipeline's result and returns a new image; the caller decides where it goes (LCM, a video).
#include <array>
#include <string>

#include <opencv2/core.hpp>

#include "common/result.hpp"
#include "vo/pipeline.hpp"

namespace kuupvo::vo {

/// BGR colour of each PointStatus, in the enum's order (the dashboard's legend repeats it).
inline constexpr std::array<std::array<unsigned char, 3>, 5> kPointStatusColours{{
    {0, 220, 0},      // inlier: green
    {0, 0, 255},      // outlier: red
    {0, 220, 255},    // mapped: yellow
    {255, 160, 0},    // tracked: blue
    {200, 200, 200},  // fresh: grey
}};
cv::Scalar point_status_colour(PointStatus status);

/// The text strip's lines for `odometry`: what the image shows below the frame.
std::array<std::string, 2> annotation_text(const Odometry& odometry);

/// The annotated frame, `width` pixels wide (in [64, 8192]), the image's height scaled alike plus the text strip;
/// 8-bit BGR. Draws on odometry.view.image, or on `fallback` (e.g. the camera frame, which then carries no points)
/// when the view is empty. Fails on a width out of range or when there is no image to draw on.
Result<cv::Mat> annotate_frame(const Odometry& odometry, int width, const cv::Mat& fallback = cv::Mat());

}  // namespace kuupvo::vo
