#pragma once
// Feature front-ends: one interface for every way of finding image features.
//
// A describing front-end (orb, sift, akaze, brisk, surf, cuda_orb) detects keypoints and describes them; the
// pipeline matches descriptors between frames (vo/matching/). A tracking front-end (klt) detects corners without
// descriptors and follows them into the next frame with its PointTracker (tracker() is not null). The pipeline
// calls, per frame:
//     if (PointTracker* t = front_end.tracker()) t->track(current, points, tracked);  // trackers only
//     front_end.detect(current, mask_of_points_already_tracked, features);           // all
// Front-ends are made by name through the table in front_end_factory.cpp.
#include <cmath>
#include <cstdint>
#include <string_view>
#include <vector>

#include <opencv2/core.hpp>

#include "common/result.hpp"

namespace kuupvo::vo {

struct Features {
    std::vector<cv::KeyPoint> keypoints;  ///< pixel positions (pt), scale (size), strength (response), octave
    cv::Mat descriptors;                  ///< row i describes keypoints[i]; empty for a tracking front-end
    bool binary = false;                  ///< descriptors are bit strings (CV_8U, Hamming), else floats (CV_32F, L2)
};

struct TrackedPoints {
    std::vector<cv::Point2f> points;  ///< position in the current image [px], one per input point
    std::vector<std::uint8_t> found;  ///< 1 where the point was followed reliably, 0 where it was lost
};

/// A pixel with both coordinates finite: a guess or prediction that exists (NaN marks none).
inline bool is_finite(const cv::Point2f& p) { return std::isfinite(p.x) && std::isfinite(p.y); }

/// Follows points from one image into the next (sparse optical flow). The tracker keeps what it prepared from the
/// image of its last call (an image pyramid), so that each frame is prepared once, not twice.
class PointTracker {
public:
    virtual ~PointTracker() = default;
    /// Follows `points`, which lie in the image of the previous call, into `current` (grey, CV_8UC1), then keeps
    /// `current` for the next call, also when this call fails (so a change of image size costs one frame). With no
    /// previous image (the first call, or after forget()) every point is lost. `guesses` is empty or holds one
    /// predicted pixel in `current` per point (non-finite where there is none), where the search starts: a good
    /// guess saves most of the work.
    virtual Status track(const cv::Mat& current, const std::vector<cv::Point2f>& points,
                         const std::vector<cv::Point2f>& guesses, TrackedPoints& out) = 0;
    /// Drops the kept image: the next call starts afresh.
    virtual void forget() = 0;
};

class FeatureFrontEnd {
public:
    virtual ~FeatureFrontEnd() = default;
    /// The config name, e.g. "orb".
    virtual std::string_view name() const = 0;
    /// Finds features in a grey image (CV_8UC1), none where `mask` (empty, or CV_8UC1 of the image's size) is 0.
    /// `out` keeps its capacity from call to call.
    virtual Status detect(const cv::Mat& image, const cv::Mat& mask, Features& out) = 0;
    /// The tracker of a tracking front-end; nullptr for a describing one.
    virtual PointTracker* tracker() { return nullptr; }
    /// Changes how many features detect() keeps (vo.features.max_features at start; lowered by load shedding).
    virtual void set_max_features(int max_features) = 0;
};

/// The checks every front-end makes on its input, with the error naming the front-end.
Status check_detect_input(std::string_view front_end, const cv::Mat& image, const cv::Mat& mask);

}  // namespace kuupvo::vo
