#include "vo/features/grid_bucketing.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

namespace kuupvo::vo {

namespace {

/// The keypoints' indices by falling response, equal responses by index (a stable sort's order), by a radix sort:
/// each response's bits turned so that unsigned order is float order, then inverted, and sorted a byte at a time
/// from the lowest, each pass stable. ORB ranks ten times its budget of candidates a frame (15 000 on KITTI), where a
/// comparison sort through the keypoints is a visible part of the features stage (docs/decisions.md).
void order_by_response(const std::vector<cv::KeyPoint>& keypoints, std::vector<int>& order) {
    const std::size_t n = keypoints.size();
    std::vector<std::uint32_t> keys(n), sorted_keys(n);
    std::vector<int> sorted(n);
    order.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        const float response = keypoints[i].response == 0.f ? 0.f : keypoints[i].response;  // -0 ranks as +0
        std::uint32_t bits;
        std::memcpy(&bits, &response, sizeof(bits));
        keys[i] = ~((bits & 0x80000000u) != 0 ? ~bits : bits | 0x80000000u);
        order[i] = static_cast<int>(i);
    }
    for (int shift = 0; shift < 32; shift += 8) {
        std::size_t start[257] = {};
        for (const std::uint32_t key : keys) ++start[((key >> shift) & 0xffu) + 1];
        for (int b = 0; b < 256; ++b) start[b + 1] += start[b];
        for (std::size_t i = 0; i < n; ++i) {
            const std::size_t to = start[(keys[i] >> shift) & 0xffu]++;
            sorted_keys[to] = keys[i];
            sorted[to] = order[i];
        }
        keys.swap(sorted_keys);
        order.swap(sorted);
    }
}

}  // namespace

void bucket_indices(const std::vector<cv::KeyPoint>& keypoints, cv::Size image_size, const GridConfig& grid,
                    int max_total, std::vector<int>& kept) {
    std::vector<int> order;
    order_by_response(keypoints, order);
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
