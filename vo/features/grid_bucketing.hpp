#pragma once
// Grid bucketing, shared by every front-end: spreads the kept features over the image (see GridConfig).
#include <vector>

#include <opencv2/core.hpp>

#include "vo/features/features_config.hpp"

namespace kuupvo::vo {

/// Indices of the keypoints to keep, strongest (by response; among equals, the earlier) first, such that no grid
/// cell holds more than its cap and at most max_total remain. With the grid disabled: the max_total strongest.
void bucket_indices(const std::vector<cv::KeyPoint>& keypoints, cv::Size image_size, const GridConfig& grid,
                    int max_total, std::vector<int>& kept);

/// bucket_indices applied in place.
void bucket_keypoints(std::vector<cv::KeyPoint>& keypoints, cv::Size image_size, const GridConfig& grid, int max_total);

/// The grid cell of `pixel` in an image of `image_size`, row by row: 0..cols * rows - 1.
int grid_cell(const cv::Point2f& pixel, cv::Size image_size, const GridConfig& grid);

/// Most features one cell may hold when at most max_total are kept: max_per_cell, or else an even share.
int grid_cell_cap(const GridConfig& grid, int max_total);

/// How many candidates to ask of a detector that takes a feature budget.
int detector_budget(const GridConfig& grid, int max_total);

}  // namespace kuupvo::vo
