// ORB: oriented FAST corners with rotated BRIEF descriptors (binary, 32 bytes).
//
// The corners are found here and only their description is OpenCV's. cv::ORB's own detection gives each of its
// candidates (ten times the budget, so that the grid can fill its cells) an orientation, a disc of 31 px around it,
// before the grid keeps one in ten; here the grid picks first and only the kept corners are oriented. The steps are
// ORB's (Rublee et al., 2011), with cv::ORB's numbers: FAST on each pyramid level, the budget split over the levels
// in a geometric series, each level's candidates ranked by the Harris measure, orientation from the intensity
// centroid. The corners, orientations and descriptors are cv::ORB's to the bit (a test compares them), so the
// trajectories are too. The descriptors are cv::ORB's, computed on this pyramid, so that it is built once a frame;
// the Harris measure and the orientation run in vector lanes. (The measured gains: docs/decisions.md.)
#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/core/hal/intrin.hpp>
#include <opencv2/features2d.hpp>
#include <opencv2/imgproc.hpp>

#include "vo/features/exact_linear_resize.hpp"
#include "vo/features/front_end_factory.hpp"
#include "vo/features/grid_bucketing.hpp"

namespace kuupvo::vo {

namespace {

// Eight 16-bit lanes: SSE2 on x86-64, NEON on the Jetson's ARM cores.
#if !CV_SIMD128
#error "the ORB front-end needs OpenCV's 128-bit universal intrinsics (SSE2 or NEON)"
#endif

/// The Harris corner measure det(M) - k trace(M)^2 of the structure tensor M over a 7x7 window centred on (x, y),
/// from 3x3 Sobel derivatives (k = 0.04, as in ORB). Reads x - 4 .. x + 5 and y - 4 .. y + 4. The sums are integers
/// and the measure is formed in single precision with ORB's normalisation, so that it ranks the corners exactly as
/// cv::ORB does: the corners, and with them the whole trajectory, are the same as with cv::ORB's detection. The
/// window's seven columns are lanes 0..6 of eight (the eighth is masked out): the measure runs for every candidate
/// FAST finds, ten times the budget, so its cost counts.
float harris_measure(const cv::Mat& image, int x, int y) {
    constexpr int kBlock = 7, kHalf = kBlock / 2;
    constexpr float kK = 0.04f;
    const cv::v_int16x8 in_window(-1, -1, -1, -1, -1, -1, -1, 0);
    // Per image row, y - 4 .. y + 4: p[u + 1] - p[u - 1] and p[u - 1] + 2 p[u] + p[u + 1] for u = -3..4.
    cv::v_int16x8 difference[kBlock + 2], smoothed[kBlock + 2];
    for (int r = 0; r < kBlock + 2; ++r) {
        const std::uint8_t* p = image.ptr<std::uint8_t>(y - kHalf - 1 + r) + x - kHalf;
        const cv::v_int16x8 left = cv::v_reinterpret_as_s16(cv::v_load_expand(p - 1));
        const cv::v_int16x8 centre = cv::v_reinterpret_as_s16(cv::v_load_expand(p));
        const cv::v_int16x8 right = cv::v_reinterpret_as_s16(cv::v_load_expand(p + 1));
        difference[r] = right - left;
        smoothed[r] = left + centre + centre + right;
    }
    cv::v_int32x4 xx = cv::v_setzero_s32(), xy = cv::v_setzero_s32(), yy = cv::v_setzero_s32();
    for (int r = 1; r <= kBlock; ++r) {
        const cv::v_int16x8 dx = (difference[r - 1] + difference[r] + difference[r] + difference[r + 1]) & in_window;
        const cv::v_int16x8 dy = (smoothed[r + 1] - smoothed[r - 1]) & in_window;
        xx += cv::v_dotprod(dx, dx);
        xy += cv::v_dotprod(dx, dy);
        yy += cv::v_dotprod(dy, dy);
    }
    const float scale = 1.f / (4 * kBlock * 255.f);
    const float scale4 = scale * scale * scale * scale;
    const auto a = static_cast<float>(cv::v_reduce_sum(xx)), b = static_cast<float>(cv::v_reduce_sum(yy)),
               c = static_cast<float>(cv::v_reduce_sum(xy));
    return (a * b - c * c - kK * (a + b) * (a + b)) * scale4;
}

/// The disc of ORB's orientation, in chunks of eight columns: each row's pixels within the disc are the lanes its
/// masks keep. The chunks start at -radius, eight columns apart, and the last one ends at +radius, so that no
/// pixel outside [-radius, radius] is read; where it overlaps the one before, its mask drops the overlap.
class OrientationDisc {
public:
    explicit OrientationDisc(int edge_threshold) : radius_(edge_threshold / 2) {
        const std::vector<int> half_widths = disc_half_widths(radius_);
        const int width = 2 * radius_ + 1;
        const int chunks = (width + kLanes - 1) / kLanes;
        for (int k = 0; k < chunks; ++k)
            chunk_start_.push_back(k + 1 < chunks ? -radius_ + kLanes * k : radius_ + 1 - kLanes);
        for (const int start : chunk_start_)
            for (int i = 0; i < kLanes; ++i) columns_.push_back(static_cast<std::int16_t>(start + i));
        masks_.assign(static_cast<std::size_t>((radius_ + 1) * chunks * kLanes), 0);
        for (int v = 0; v <= radius_; ++v) {
            const int half_width = half_widths[static_cast<std::size_t>(v)];
            for (int k = 0; k < chunks; ++k) {
                for (int i = 0; i < kLanes; ++i) {
                    const int u = chunk_start_[static_cast<std::size_t>(k)] + i;
                    const bool covered_before = k > 0 && u < chunk_start_[static_cast<std::size_t>(k - 1)] + kLanes;
                    if (std::abs(u) <= half_width && !covered_before) masks_[index(v, k, i)] = -1;
                }
            }
        }
    }

    /// The direction [deg, 0..360) from (x, y) to the intensity centroid of the disc around it. The moments are
    /// integers, so the angle is cv::ORB's to the bit.
    float centroid_angle(const cv::Mat& image, int x, int y) const {
        cv::v_int32x4 m10 = cv::v_setzero_s32(), m01 = cv::v_setzero_s32();
        const int chunks = static_cast<int>(chunk_start_.size());
        for (int v = -radius_; v <= radius_; ++v) {
            const std::uint8_t* row = image.ptr<std::uint8_t>(y + v) + x;
            const cv::v_int16x8 row_index = cv::v_setall_s16(static_cast<short>(v));
            for (int k = 0; k < chunks; ++k) {
                const cv::v_int16x8 pixels =
                    cv::v_reinterpret_as_s16(cv::v_load_expand(row + chunk_start_[static_cast<std::size_t>(k)])) &
                    cv::v_load(&masks_[index(std::abs(v), k, 0)]);
                m10 += cv::v_dotprod(pixels, cv::v_load(&columns_[static_cast<std::size_t>(k * kLanes)]));
                m01 += cv::v_dotprod(pixels, row_index);
            }
        }
        // OpenCV's atan2 approximation, as cv::ORB's: the same angles give the same descriptors.
        return cv::fastAtan2(static_cast<float>(cv::v_reduce_sum(m01)), static_cast<float>(cv::v_reduce_sum(m10)));
    }

private:
    static constexpr int kLanes = 8;

    /// Per row distance v from the centre, the disc's half width: cv::ORB's disc, so that the angles are its own
    /// at every patch size. Up to about r / sqrt(2) the circle's round(sqrt(r^2 - v^2)); the rows beyond mirror
    /// those, so that the disc is the same turned by 90 degrees. For ORB's 31 px: 31 px across at the middle row,
    /// 7 at the top and bottom.
    static std::vector<int> disc_half_widths(int radius) {
        std::vector<int> half_widths(static_cast<std::size_t>(radius + 2), 0);
        const double diagonal = radius * std::sqrt(2.0) / 2;
        const int last_circle_row = static_cast<int>(std::floor(diagonal + 1));
        for (int v = 0; v <= last_circle_row; ++v)
            half_widths[static_cast<std::size_t>(v)] = cvRound(std::sqrt(static_cast<double>(radius * radius - v * v)));
        // From the outermost row in to the diagonal, each row takes the next distinct width's row index from the
        // middle out: the disc's outline mirrored across the diagonal.
        int column = 0;
        for (int v = radius; v >= static_cast<int>(std::ceil(diagonal)); --v) {
            while (half_widths[static_cast<std::size_t>(column)] == half_widths[static_cast<std::size_t>(column + 1)])
                ++column;
            half_widths[static_cast<std::size_t>(v)] = column;
            ++column;
        }
        half_widths.resize(static_cast<std::size_t>(radius + 1));
        return half_widths;
    }
    std::size_t index(int row_distance, int chunk, int lane) const {
        return static_cast<std::size_t>((row_distance * static_cast<int>(chunk_start_.size()) + chunk) * kLanes + lane);
    }

    int radius_;
    std::vector<int> chunk_start_;       // the column of each chunk's first lane
    std::vector<std::int16_t> columns_;  // the column of every lane, chunk after chunk
    std::vector<std::int16_t> masks_;    // -1 for a lane inside the disc, per row distance and chunk
};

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
        : config_(config.orb),
          grid_(config.grid),
          max_features_(config.max_features),
          describer_(std::move(describer)),
          disc_(config.orb.edge_threshold) {}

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
                k.angle = disc_.centroid_angle(level, static_cast<int>(std::lround(k.pt.x / scale)),
                                               static_cast<int>(std::lround(k.pt.y / scale)));
            }
            out.keypoints.swap(candidates_);
            describe(out);
        } catch (const cv::Exception& e) {
            return make_error(std::string("orb: OpenCV failed: ") + e.what());
        }
        out.binary = true;
        return {};
    }

private:
    /// The descriptors of `out.keypoints`, level by level on the pyramid the corners were found on; the keypoints
    /// ordered by level, as cv::ORB's compute() orders them. That would build the pyramid again, work done already
    /// for the corners. Given one level with its keypoints at the level's own
    /// positions (octave 0), it blurs the level and samples its pattern around cvRound(position), as it would on its
    /// own pyramid around cvRound(position / scale): the positions here are that same single-precision product, so
    /// the descriptors are the same to the bit.
    void describe(Features& out) {
        std::stable_sort(out.keypoints.begin(), out.keypoints.end(),
                         [](const cv::KeyPoint& a, const cv::KeyPoint& b) { return a.octave < b.octave; });
        out.descriptors.create(static_cast<int>(out.keypoints.size()), describer_->descriptorSize(), CV_8U);
        auto first = out.keypoints.begin();
        while (first != out.keypoints.end()) {
            const int level = first->octave;
            const auto last =
                std::find_if(first, out.keypoints.end(), [level](const cv::KeyPoint& k) { return k.octave != level; });
            const float to_level = 1.f / level_scale(level);
            level_keypoints_.assign(first, last);
            for (cv::KeyPoint& k : level_keypoints_) {
                k.pt = cv::Point2f(k.pt.x * to_level, k.pt.y * to_level);
                k.octave = 0;
            }
            describer_->compute(levels_[static_cast<std::size_t>(level)], level_keypoints_, level_descriptors_);
            // compute() keeps the given orientations, and drops no keypoint: all lie edge_threshold inside.
            const int begin_row = static_cast<int>(first - out.keypoints.begin());
            const int rows = static_cast<int>(last - first);
            if (level_descriptors_.rows != rows)
                throw cv::Exception(cv::Error::StsInternal,
                                    "a keypoint of pyramid level " + std::to_string(level) + " lost its descriptor",
                                    "describe", __FILE__, __LINE__);
            level_descriptors_.copyTo(out.descriptors.rowRange(begin_row, begin_row + rows));
            first = last;
        }
    }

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
                resize_.resize(levels_[static_cast<std::size_t>(l - 1)], level, size);
            }
            const int wanted = l == levels - 1 ? std::max(0, budget - assigned) : cvRound(share);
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
    OrientationDisc disc_;
    ExactLinearResize resize_;
    // Buffers reused from frame to frame.
    std::vector<cv::Mat> levels_;
    std::vector<cv::KeyPoint> candidates_, level_corners_, level_keypoints_;
    cv::Mat level_descriptors_;
};

}  // namespace

Result<std::unique_ptr<FeatureFrontEnd>> make_orb_front_end(const FeaturesConfig& config) {
    const OrbConfig& c = config.orb;
    // Only its description is used, of one pyramid level at a time: the same patch (edge_threshold) as the corners
    // were found with.
    auto describer = cv::ORB::create(detector_budget(config.grid, config.max_features),
                                     static_cast<float>(c.scale_factor), /*nlevels=*/1, c.edge_threshold,
                                     /*firstLevel=*/0, /*WTA_K=*/2, cv::ORB::HARRIS_SCORE,
                                     /*patchSize=*/c.edge_threshold, c.fast_threshold);
    return std::unique_ptr<FeatureFrontEnd>(std::make_unique<OrbFrontEnd>(config, describer));
}

}  // namespace kuupvo::vo
