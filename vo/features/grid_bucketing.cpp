#include "vo/features/grid_bucketing.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

namespace kuupvo::vo {

namespace {

/// One 64-bit key per keypoint: the response in the high half (its bits turned so that unsigned order is float
/// order, then inverted) and the index in the low half. Ascending keys are the keypoints by falling response, equal
/// responses by index: a stable sort's order.
void response_keys(const std::vector<cv::KeyPoint>& keypoints, std::vector<std::uint64_t>& keys) {
    keys.resize(keypoints.size());
    for (std::size_t i = 0; i < keypoints.size(); ++i) {
        const float response = keypoints[i].response == 0.f ? 0.f : keypoints[i].response;  // -0 ranks as +0
        std::uint32_t bits;
        std::memcpy(&bits, &response, sizeof(bits));
        const std::uint32_t ascending = (bits & 0x80000000u) != 0 ? ~bits : bits | 0x80000000u;
        keys[i] = static_cast<std::uint64_t>(~ascending) << 32 | static_cast<std::uint32_t>(i);
    }
}

}  // namespace

// The keypoints are ranked a chunk at a time (the next strongest, found by nth_element, then sorted) until the
// total is kept: ORB on KITTI ranks 15 000 candidates a frame to keep 1500, and a stable sort of indices through
// the keypoints took 0.8 ms of it, sorting all the keys 0.4 ms.
void bucket_indices(const std::vector<cv::KeyPoint>& keypoints, cv::Size image_size, const GridConfig& grid,
                    int max_total, std::vector<int>& kept) {
    std::vector<std::uint64_t> keys;
    response_keys(keypoints, keys);
    const auto total = static_cast<std::size_t>(max_total);
    const int cap = grid.enabled ? grid_cell_cap(grid, max_total) : max_total;
    std::vector<int> count(grid.enabled ? static_cast<std::size_t>(grid.cols * grid.rows) : 0, 0);
    kept.clear();
    std::size_t chunk = 2 * total;
    for (auto begin = keys.begin(); begin != keys.end() && kept.size() < total; chunk *= 2) {
        const auto left = static_cast<std::size_t>(keys.end() - begin);
        const auto end = begin + static_cast<std::ptrdiff_t>(std::min(chunk, left));
        std::nth_element(begin, end - 1, keys.end());
        std::sort(begin, end);
        for (auto key = begin; key != end && kept.size() < total; ++key) {
            const auto index = static_cast<int>(*key & 0xffffffffu);
            if (grid.enabled) {
                const cv::Point2f& p = keypoints[static_cast<std::size_t>(index)].pt;
                int& in_cell = count[static_cast<std::size_t>(grid_cell(p, image_size, grid))];
                if (in_cell >= cap) continue;
                ++in_cell;
            }
            kept.push_back(index);
        }
        begin = end;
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
