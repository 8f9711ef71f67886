// ORB: oriented FAST corners with rotated BRIEF descriptors (binary, 32 bytes).
//
// The corners are found here and only their description is OpenCV's. cv::ORB's own detection gives each of its
// candidates (ten times the budget, so that the grid can fill its cells) an orientation, a disc of 31 px around it,
// before the grid keeps one in ten; here the grid picks first and only the kept corners are oriented. The steps are
// ORB's (Rublee et al., 2011), with cv::ORB's numbers: FAST on each pyramid level, the budget split over the levels
// in a geometric series, each level's candidates ranked by the Harris measure, orientation from the intensity
// centroid. The corners, orientations and descriptors are cv::ORB's to the bit (a test compares them), so the
// trajectories are too. Callgrind, KITTI's 1226x370 with config/kitti.json: 172 -> 123 million instructions per
// frame for the front-end.
#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "vo/features/front_end_factory.hpp"
#include "vo/features/grid_bucketing.hpp"

namespace kuupvo::vo {

namespace {

/// The Harris corner measure det(M) - k trace(M)^2 of the structure tensor M over a 7x7 window centred on (x, y),
/// from 3x3 Sobel derivatives (k = 0.04, as in ORB). Needs 4 px of image around. The sums are integers and the
/// measure is formed in single precision with ORB's normalisation, so that it ranks the corners exactly as cv::ORB
/// does: the corners, and with them the whole trajectory, are the same as with cv::ORB's detection.
float harris_measure(const cv::Mat& image, int x, int y) {
    constexpr int kBlock = 7, kHalf = kBlock / 2;
    constexpr float kK = 0.04f;
    const int step = static_cast<int>(image.step);
    int xx = 0, xy = 0, yy = 0;
    for (int v = -kHalf; v <= kHalf; ++v) {
        const std::uint8_t* row = image.ptr<std::uint8_t>(y + v) + x;
        for (int u = -kHalf; u <= kHalf; ++u) {
            const std::uint8_t* p = row + u;
            const int dx = (p[1 - step] + 2 * p[1] + p[1 + step]) - (p[-1 - step] + 2 * p[-1] + p[-1 + step]);
            const int dy = (p[step - 1] + 2 * p[step] + p[step + 1]) - (p[-step - 1] + 2 * p[-step] + p[-step + 1]);
            xx += dx * dx;
            xy += dx * dy;
            yy += dy * dy;
        }
    }
    const float scale = 1.f / (4 * kBlock * 255.f);
    const float scale4 = scale * scale * scale * scale;
    const auto a = static_cast<float>(xx), b = static_cast<float>(yy), c = static_cast<float>(xy);
    return (a * b - c * c - kK * (a + b) * (a + b)) * scale4;
}

/// The direction [deg, 0..360) from (x, y) to the intensity centroid of the disc of `radius` around it.
float centroid_angle(const cv::Mat& image, int x, int y, const std::vector<int>& half_widths) {
    const int radius = static_cast<int>(half_widths.size()) - 1;
    int m10 = 0, m01 = 0;
    for (int v = -radius; v <= radius; ++v) {
        const std::uint8_t* row = image.ptr<std::uint8_t>(y + v) + x;
        const int w = half_widths[static_cast<std::size_t>(std::abs(v))];
        int row_sum = 0, row_moment = 0;
        for (int u = -w; u <= w; ++u) {
            row_sum += row[u];
            row_moment += u * row[u];
        }
        m10 += row_moment;
        m01 += v * row_sum;
    }
    // OpenCV's atan2 approximation, as cv::ORB's: the same angles give the same descriptors.
    return cv::fastAtan2(static_cast<float>(m01), static_cast<float>(m10));
}

/// Keeps the `count` strongest keypoints of [first, last) at its front; returns the new end.
std::vector<cv::KeyPoint>::iterator keep_strongest(std::vector<cv::KeyPoint>::iterator first,
                                                    std::vector<cv::KeyPoint>::iterator last, int count) {
    if (last - first <= count) return last;
    const auto end = first + count;
    std::nth_element(first, end, last,
                     [](const cv::KeyPoint& a, const cv::KeyPoint& b) { return a.response > b.response; });
    return end;
}

class OrbFrontEnd final : public FeatureFrontEnd {
public:
    OrbFrontEnd(const FeaturesConfig& config, cv::Ptr<cv::ORB> describer)
        : config_(config.orb), grid_(config.grid), max_features_(config.max_features),
          describer_(std::move(describer)) {
        // The disc of the descriptor's patch: the pixels within radius + 1/2 of the centre (for ORB's 31 px, the
        // same disc as OpenCV's ORB measures: 31 px across at the middle row, 7 at the top and bottom).
        const double radius = config_.edge_threshold / 2 + 0.5;
        for (int v = 0; v <= config_.edge_threshold / 2; ++v)
            half_widths_.push_back(static_cast<int>(std::floor(std::sqrt(radius * radius - v * v))));
    }

    std::string_view name() const override { return "orb"; }
    void set_max_features(int max_features) override { max_features_ = max_features; }

    Status detect(const cv::Mat& image, const cv::Mat& mask, Features& out) override {
        if (auto ok = check_detect_input("orb", image, mask); !ok) return ok;
        try {
            find_corners(image, mask);
            bucket_keypoints(candidates_, image.size(), grid_, max_features_);
            for (cv::KeyPoint& k : candidates_) {
                const cv::Mat& level = levels_[static_cast<std::size_t>(k.octave)];
                const float scale = level_scale(k.octave);
                k.angle = centroid_angle(level, static_cast<int>(std::lround(k.pt.x / scale)),
                                         static_cast<int>(std::lround(k.pt.y / scale)), half_widths_);
            }
            out.keypoints.swap(candidates_);
            // compute() keeps the given orientations, and drops no keypoint: all lie edge_threshold inside.
            describer_->compute(image, out.keypoints, out.descriptors);
        } catch (const cv::Exception& e) {
            return make_error(std::string("orb: OpenCV failed: ") + e.what());
        }
        out.binary = true;
        return {};
    }

private:
    /// The scale of pyramid level `level` against the image. cv::ORB holds its scale factor in single precision,
    /// and so do the levels here: the keypoints' positions then agree with its to the last bit.
    float level_scale(int level) const {
        return static_cast<float>(std::pow(static_cast<double>(static_cast<float>(config_.scale_factor)), level));
    }

    /// FAST corners on every pyramid level, edge_threshold inside the level's border and where `mask` allows, each
    /// level's strongest by FAST score (twice its share of the budget), then by the Harris measure (its share), in
    /// candidates_ with level-0 positions.
    void find_corners(const cv::Mat& image, const cv::Mat& mask) {
        candidates_.clear();
        const int levels = config_.n_levels;
        const int budget = detector_budget(grid_, max_features_);
        // Each level's share of the budget falls by 1 / scale_factor from level to level, as in OpenCV's ORB.
        const float factor = 1.f / static_cast<float>(config_.scale_factor);
        float share = static_cast<float>(budget) * (1 - factor) /
                      (1 - static_cast<float>(std::pow(static_cast<double>(factor), levels)));
        int assigned = 0;
        levels_.resize(static_cast<std::size_t>(levels));
        for (int l = 0; l < levels; ++l) {
            const float scale = level_scale(l);
            cv::Mat& level = levels_[static_cast<std::size_t>(l)];
            if (l == 0) {
                level = image;
            } else {
                const cv::Size size(cvRound(static_cast<float>(image.cols) / scale),
                                    cvRound(static_cast<float>(image.rows) / scale));
                cv::resize(levels_[static_cast<std::size_t>(l - 1)], level, size, 0, 0, cv::INTER_LINEAR_EXACT);
            }
            const int wanted = l == levels - 1 ? std::max(0, budget - assigned)
                                               : cvRound(share);
            assigned += wanted;
            share *= factor;
            const int border = config_.edge_threshold;
            if (level.cols <= 2 * border || level.rows <= 2 * border || wanted == 0) continue;
            const cv::Rect inner(border, border, level.cols - 2 * border, level.rows - 2 * border);
            // FAST needs 3 px around a candidate, and its non-maximum suppression the candidates next to it: it runs
            // on the inner part with 4 px more, so that a corner at the inner part's edge is judged as in the whole.
            const cv::Rect searched(inner.x - 4, inner.y - 4, inner.width + 8, inner.height + 8);
            level_corners_.clear();
            cv::FAST(level(searched), level_corners_, config_.fast_threshold, /*nonmaxSuppression=*/true);
            const auto first = static_cast<std::ptrdiff_t>(candidates_.size());
            for (cv::KeyPoint k : level_corners_) {
                k.pt += cv::Point2f(static_cast<float>(searched.x), static_cast<float>(searched.y));
                if (!inner.contains(cv::Point(static_cast<int>(k.pt.x), static_cast<int>(k.pt.y)))) continue;
                const cv::Point2f at_level_0 = k.pt * scale;
                const int row = std::min(image.rows - 1, static_cast<int>(at_level_0.y));
                const int col = std::min(image.cols - 1, static_cast<int>(at_level_0.x));
                if (!mask.empty() && mask.at<std::uint8_t>(row, col) == 0) continue;
                candidates_.push_back(k);
            }
            auto begin = candidates_.begin() + first;
            auto end = keep_strongest(begin, candidates_.end(), 2 * wanted);
            for (auto it = begin; it != end; ++it)
                it->response = harris_measure(level, static_cast<int>(it->pt.x), static_cast<int>(it->pt.y));
            end = keep_strongest(begin, end, wanted);
            candidates_.erase(end, candidates_.end());
            for (auto it = candidates_.begin() + first; it != candidates_.end(); ++it) {
                it->pt *= scale;
                it->size = static_cast<float>(config_.edge_threshold) * scale;
                it->octave = l;
            }
        }
    }

    OrbConfig config_;
    GridConfig grid_;
    int max_features_;
    cv::Ptr<cv::ORB> describer_;
    std::vector<int> half_widths_;  // of the orientation disc, per row distance from its centre
    // Buffers reused from frame to frame.
    std::vector<cv::Mat> levels_;
    std::vector<cv::KeyPoint> candidates_, level_corners_;
};

}  // namespace

Result<std::unique_ptr<FeatureFrontEnd>> make_orb_front_end(const FeaturesConfig& config) {
    const OrbConfig& c = config.orb;
    // Only its description is used: the same pyramid (scale_factor, n_levels) and patch (edge_threshold) as the
    // corners were found on.
    auto describer = cv::ORB::create(detector_budget(config.grid, config.max_features),
                                     static_cast<float>(c.scale_factor), c.n_levels, c.edge_threshold,
                                     /*firstLevel=*/0, /*WTA_K=*/2, cv::ORB::HARRIS_SCORE,
                                     /*patchSize=*/c.edge_threshold, c.fast_threshold);
    return std::unique_ptr<FeatureFrontEnd>(std::make_unique<OrbFrontEnd>(config, describer));
}

}  // namespace kuupvo::vo
