// KLT: FAST or Shi-Tomasi corners, followed from frame to frame by pyramidal Lucas-Kanade optical flow. A point
// counts as found only when tracking it back from the new image lands it near where it started.
#include <algorithm>
#include <cmath>

#include <opencv2/features2d.hpp>
#include <opencv2/video/tracking.hpp>

#include "common/log.hpp"
#include "vo/features/front_end_factory.hpp"
#include "vo/features/grid_bucketing.hpp"

namespace kuupvo::vo {

namespace {

/// The pixels of an image of `size` that Lucas-Kanade can interpolate.
cv::Rect2f interior(cv::Size size) {
    return cv::Rect2f(0, 0, static_cast<float>(size.width - 1), static_cast<float>(size.height - 1));
}

class KltFrontEnd final : public FeatureFrontEnd, public PointTracker {
public:
    explicit KltFrontEnd(const FeaturesConfig& config)
        : config_(config.klt), grid_(config.grid), max_features_(config.max_features) {
        if (config_.corners == CornerType::fast) {
            corners_ = cv::FastFeatureDetector::create(config_.fast_threshold, /*nonmaxSuppression=*/true);
        } else {
            corners_ = cv::GFTTDetector::create(detector_budget(grid_, max_features_), config_.quality_level,
                                                config_.min_distance_px, /*blockSize=*/3, /*useHarris=*/false);
        }
    }

    std::string_view name() const override { return "klt"; }
    PointTracker* tracker() override { return this; }
    void set_max_features(int max_features) override { max_features_ = max_features; }

    Status detect(const cv::Mat& image, const cv::Mat& mask, Features& out) override {
        if (auto ok = check_detect_input("klt", image, mask); !ok) return ok;
        try {
            corners_->detect(image, out.keypoints, mask);
        } catch (const cv::Exception& e) {
            return make_error(std::string("klt: OpenCV failed: ") + e.what());
        }
        // Shi-Tomasi corners come strongest first but may carry no response; their rank then stands in for it.
        for (std::size_t i = 0; i < out.keypoints.size(); ++i)
            if (out.keypoints[i].response == 0) out.keypoints[i].response = -static_cast<float>(i);
        bucket_keypoints(out.keypoints, image.size(), grid_, max_features_);
        out.descriptors.release();
        out.binary = false;
        return {};
    }

    void forget() override { previous_size_ = cv::Size(); }

    Status track(const cv::Mat& current, const std::vector<cv::Point2f>& points,
                 const std::vector<cv::Point2f>& guesses, TrackedPoints& out) override {
        const bool guessed = !guesses.empty() && guesses.size() == points.size();
        out.points = points;
        out.found.assign(points.size(), 0);
        if (auto ok = check_detect_input("klt", current, cv::Mat()); !ok) {
            forget();
            return ok;
        }
        const cv::Size window(config_.window_px, config_.window_px);
        try {
            // Each image's pyramid is built once: it serves both directions here and the next frame's tracking.
            std::swap(previous_pyramid_, current_pyramid_);
            cv::buildOpticalFlowPyramid(current, current_pyramid_, window, config_.pyramid_levels);
        } catch (const cv::Exception& e) {
            forget();
            return make_error(std::string("klt: OpenCV failed: ") + e.what());
        }
        const cv::Size previous_size = previous_size_;
        previous_size_ = current.size();
        if (previous_size.empty() || points.empty()) return {};
        if (previous_size != current.size())
            return make_error(log::str("klt: the image is ", current.cols, "x", current.rows, ", the one before ",
                                       previous_size.width, "x", previous_size.height));
        if (!guesses.empty() && !guessed)
            return make_error(log::str("klt: ", guesses.size(), " guesses for ", points.size(), " points"));
        try {
            // The points with a guess: a short search from it. The others, and those the short search lost (a guess
            // is wrong when the motion changes), the full search from their start; but not a point guessed outside
            // the image, which has most likely left it: the full search rarely finds one, at a large share of its
            // cost.
            const cv::Rect2f inside = interior(current.size());
            const auto has_guess = [&](std::size_t i) { return guessed && is_finite(guesses[i]); };
            select(points, has_guess);
            selected_guesses_.clear();
            for (const std::size_t i : selected_) selected_guesses_.push_back(guesses[i]);
            follow(selected_points_, &selected_guesses_, current.size(), followed_);
            scatter(out);
            select(points,
                   [&](std::size_t i) { return out.found[i] == 0 && !(has_guess(i) && !inside.contains(guesses[i])); });
            follow(selected_points_, nullptr, current.size(), followed_);
            scatter(out);
        } catch (const cv::Exception& e) {
            return make_error(std::string("klt: OpenCV failed: ") + e.what());
        }
        return {};
    }

private:
    /// Keeps in selected_ the indices i of `points` where `chosen(i)`, their points in selected_points_.
    template <class Chosen>
    void select(const std::vector<cv::Point2f>& points, Chosen chosen) {
        selected_.clear();
        selected_points_.clear();
        for (std::size_t i = 0; i < points.size(); ++i) {
            if (!chosen(i)) continue;
            selected_.push_back(i);
            selected_points_.push_back(points[i]);
        }
    }
    /// Writes followed_, the result for the selected points, into their places in `out`.
    void scatter(TrackedPoints& out) const {
        for (std::size_t k = 0; k < selected_.size(); ++k) {
            out.points[selected_[k]] = followed_.points[k];
            out.found[selected_[k]] = followed_.found[k];
        }
    }
    /// Lucas-Kanade from the previous pyramid into the current one, from `guesses` (when given) through
    /// guided_pyramid_levels in the guided window, else from `points` through every level in the full window; then
    /// the backward check (guided window, guided_backward_pyramid_levels or backward_pyramid_levels).
    void follow(const std::vector<cv::Point2f>& points, const std::vector<cv::Point2f>* guesses, cv::Size size,
                TrackedPoints& out) {
        out.points = guesses != nullptr ? *guesses : points;
        out.found.assign(points.size(), 0);
        if (points.empty()) return;
        const cv::Size window(config_.window_px, config_.window_px);
        const cv::Size guided_window(config_.guided_window_px, config_.guided_window_px);
        const cv::TermCriteria stop(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, config_.max_iterations,
                                    config_.epsilon);
        const int levels = guesses != nullptr ? std::min(config_.guided_pyramid_levels, config_.pyramid_levels)
                                              : config_.pyramid_levels;
        // No error output: OpenCV would spend another pass over each window on it, and nothing reads it.
        cv::calcOpticalFlowPyrLK(previous_pyramid_, current_pyramid_, points, out.points, forward_found_, cv::noArray(),
                                 guesses != nullptr ? guided_window : window, levels, stop,
                                 guesses != nullptr ? cv::OPTFLOW_USE_INITIAL_FLOW : 0, config_.min_eigen_threshold);
        const bool checked = config_.forward_backward_px > 0;
        if (checked) {
            // From where the guess's error, reversed, puts it: as far from the start as the forward search began
            // from its end, so that a search that slid onto a wrong feature is not let through by a backward search
            // begun at the right answer.
            back_ = points;
            if (guesses != nullptr)
                for (std::size_t i = 0; i < points.size(); ++i) back_[i] += out.points[i] - (*guesses)[i];
            const int backward_levels =
                guesses != nullptr ? config_.guided_backward_pyramid_levels : config_.backward_pyramid_levels;
            cv::calcOpticalFlowPyrLK(current_pyramid_, previous_pyramid_, out.points, back_, backward_found_,
                                     cv::noArray(), guided_window, std::min(backward_levels, config_.pyramid_levels),
                                     stop, cv::OPTFLOW_USE_INITIAL_FLOW, config_.min_eigen_threshold);
        }
        const cv::Rect2f inside = interior(size);
        const double limit2 = config_.forward_backward_px * config_.forward_backward_px;
        for (std::size_t i = 0; i < points.size(); ++i) {
            bool agrees = true;
            if (checked) {
                const cv::Point2f d = back_[i] - points[i];
                const double drift2 = static_cast<double>(d.x) * d.x + static_cast<double>(d.y) * d.y;
                agrees = backward_found_[i] && drift2 <= limit2;
            }
            out.found[i] = forward_found_[i] && agrees && inside.contains(out.points[i]);
        }
    }

    KltConfig config_;
    GridConfig grid_;
    int max_features_;
    cv::Ptr<cv::Feature2D> corners_;
    cv::Size previous_size_;  // of the image previous_pyramid_ holds after the swap; empty: none
    // Buffers reused from frame to frame.
    std::vector<cv::Mat> previous_pyramid_, current_pyramid_;
    std::vector<cv::Point2f> back_;
    std::vector<std::size_t> selected_;
    std::vector<cv::Point2f> selected_points_, selected_guesses_;
    TrackedPoints followed_;
    std::vector<std::uint8_t> forward_found_, backward_found_;
};

}  // namespace

Result<std::unique_ptr<FeatureFrontEnd>> make_klt_front_end(const FeaturesConfig& config) {
    return std::unique_ptr<FeatureFrontEnd>(std::make_unique<KltFrontEnd>(config));
}

}  // namespace kuupvo::vo
