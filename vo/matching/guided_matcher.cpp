#include "vo/matching/guided_matcher.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/core/hal/hal.hpp>

#include "common/log.hpp"
#include "vo/matching/descriptor_matcher.hpp"
#include "vo/matching/hamming_distance.hpp"

namespace kuupvo::vo {

Status GuidedMatcher::match(const cv::Mat& query_descriptors, const std::vector<cv::Point2f>& predicted,
                            const Features& train, std::vector<cv::DMatch>& out) {
    out.clear();
    if (static_cast<int>(predicted.size()) != query_descriptors.rows)
        return make_error(log::str("guided matching: ", predicted.size(), " predicted positions for ",
                                   query_descriptors.rows, " map point descriptors"));
    Features query;
    query.descriptors = query_descriptors;  // a header only: no copy of the descriptors
    query.binary = train.binary;
    query.keypoints.resize(predicted.size());
    if (auto ok = check_matchable(query, train); !ok) return ok;
    if (predicted.empty() || train.keypoints.empty()) return {};

    // Bucket the train keypoints into cells one window wide, so a query looks at 3x3 cells only.
    const double cell = config_.guided.window_px;
    float max_x = 0, max_y = 0;
    for (const auto& k : train.keypoints) {
        max_x = std::max(max_x, k.pt.x);
        max_y = std::max(max_y, k.pt.y);
    }
    const int cols = static_cast<int>(max_x / cell) + 1, rows = static_cast<int>(max_y / cell) + 1;
    const auto cell_of = [cell](float coordinate) { return static_cast<int>(std::floor(coordinate / cell)); };
    // Keypoints lie in the image, but a detector may put one a fraction of a pixel outside it.
    const auto train_cell = [&](const cv::Point2f& p) {
        return static_cast<std::size_t>(std::clamp(cell_of(p.y), 0, rows - 1) * cols +
                                        std::clamp(cell_of(p.x), 0, cols - 1));
    };
    cell_start_.assign(static_cast<std::size_t>(cols * rows + 1), 0);
    for (const auto& k : train.keypoints) ++cell_start_[train_cell(k.pt) + 1];
    for (std::size_t c = 1; c < cell_start_.size(); ++c) cell_start_[c] += cell_start_[c - 1];
    cell_fill_.assign(cell_start_.begin(), cell_start_.end() - 1);
    cell_members_.resize(train.keypoints.size());
    for (std::size_t j = 0; j < train.keypoints.size(); ++j)
        cell_members_[static_cast<std::size_t>(cell_fill_[train_cell(train.keypoints[j].pt)]++)] = static_cast<int>(j);

    const int length = train.descriptors.cols;
    const auto distance = [&](int i, int j) -> float {
        if (train.binary)
            return static_cast<float>(hamming_distance(query_descriptors.ptr<std::uint8_t>(i),
                                                       train.descriptors.ptr<std::uint8_t>(j), length));
        return std::sqrt(cv::hal::normL2Sqr_(query_descriptors.ptr<float>(i), train.descriptors.ptr<float>(j), length));
    };
    const double window2 = cell * cell;
    for (int i = 0; i < query_descriptors.rows; ++i) {
        const cv::Point2f& p = predicted[static_cast<std::size_t>(i)];
        if (!std::isfinite(p.x) || !std::isfinite(p.y)) continue;
        float best = std::numeric_limits<float>::infinity(), second = best;
        int best_j = -1;
        const int cx = cell_of(p.x), cy = cell_of(p.y);
        for (int y = std::max(cy - 1, 0); y <= std::min(cy + 1, rows - 1); ++y) {
            for (int x = std::max(cx - 1, 0); x <= std::min(cx + 1, cols - 1); ++x) {
                const std::size_t c = static_cast<std::size_t>(y * cols + x);
                for (int m = cell_start_[c]; m < cell_start_[c + 1]; ++m) {
                    const int j = cell_members_[static_cast<std::size_t>(m)];
                    const cv::Point2f d = train.keypoints[static_cast<std::size_t>(j)].pt - p;
                    if (static_cast<double>(d.x) * d.x + static_cast<double>(d.y) * d.y > window2) continue;
                    const float dist = distance(i, j);
                    if (dist < best) {
                        second = best;
                        best = dist;
                        best_j = j;
                    } else if (dist < second) {
                        second = dist;
                    }
                }
            }
        }
        if (best_j < 0) continue;
        if (config_.max_distance > 0 && best > config_.max_distance) continue;
        if (config_.filter == MatchFilter::ratio_test && std::isfinite(second) && !(best < config_.ratio * second))
            continue;
        out.emplace_back(i, best_j, best);
    }
    keep_one_match_per_train(out);
    return {};
}

}  // namespace kuupvo::vo
