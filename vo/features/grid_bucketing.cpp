#include "vo/features/grid_bucketing.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace kuupvo::vo {

void bucket_indices(const std::vector<cv::KeyPoint>& keypoints, cv::Size image_size, const GridConfig& grid,
                    int max_total, std::vector<int>& kept) {
    std::vector<int> order(keypoints.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&keypoints](int a, int b) {
        return keypoints[static_cast<std::size_t>(a)].response > keypoints[static_cast<std::size_t>(b)].response;
    });
    const auto total = static_cast<std::size_t>(max_total);
    kept.clear();
    if (!grid.enabled) {
        kept.assign(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(std::min(total, order.size())));
        return;
    }
    const int cap = grid_cell_cap(grid, max_total);
    std::vector<int> count(static_cast<std::size_t>(grid.cols * grid.rows), 0);
    for (std::size_t i = 0; i < order.size() && kept.size() < total; ++i) {
        const cv::Point2f& p = keypoints[static_cast<std::size_t>(order[i])].pt;
        int& in_cell = count[static_cast<std::size_t>(grid_cell(p, image_size, grid))];
        if (in_cell >= cap) continue;
        ++in_cell;
        kept.push_back(order[i]);
    }
}

void bucket_keypoints(std::vector<cv::KeyPoint>& keypoints, cv::Size image_size, const GridConfig& grid,
                      int max_total) {
    std::vector<int> kept;
    bucket_indices(keypoints, image_size, grid, max_total, kept);
    std::vector<cv::KeyPoint> selected;
    selected.reserve(kept.size());
    for (int i : kept) selected.push_back(keypoints[static_cast<std::size_t>(i)]);
    keypoints.swap(selected);
}

int grid_cell(const cv::Point2f& pixel, cv::Size image_size, const GridConfig& grid) {
    const int col = std::clamp(static_cast<int>(pixel.x * grid.cols / image_size.width), 0, grid.cols - 1);
    const int row = std::clamp(static_cast<int>(pixel.y * grid.rows / image_size.height), 0, grid.rows - 1);
    return row * grid.cols + col;
}

int grid_cell_cap(const GridConfig& grid, int max_total) {
    const int cells = grid.cols * grid.rows;
    return grid.max_per_cell > 0 ? grid.max_per_cell : (max_total + cells - 1) / cells;
}

int detector_budget(const GridConfig& grid, int max_total) {
    if (!grid.enabled) return max_total;
    return static_cast<int>(std::ceil(max_total * grid.oversample));
}

}  // namespace kuupvo::vo
