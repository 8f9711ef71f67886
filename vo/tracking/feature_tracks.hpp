#pragma once
// Feature tracks: each image feature followed from frame to frame for as long as it stays in view, with what the
// pipeline learnt about it (its map point, the keyframe it was first seen in). Long tracks are what a slow rover
// needs: a point seen over many frames gathers the baseline for triangulation that two neighbouring frames lack.
//
// Two ways of following, chosen by the front-end:
//   - a tracking front-end (klt) flows the tracks' pixels into the new image, then detects corners in the gaps;
//   - a describing front-end (orb, sift, ...) detects features in the new image and matches the tracks'
//     descriptors to them: first by guided matching around a predicted pixel (the projection of the track's map
//     point through the predicted pose), then by descriptor matching (ratio test or cross-check) for the rest.
// Features that continue no track start new ones. Per frame:
//     tracks.find(image, max, predicted); // detection, or optical flow from the predicted pixels plus detection
//                                         // in the gaps
//     tracks.associate(predicted);        // descriptor matching (nothing to do for a tracking front-end)
#include <limits>
#include <optional>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "common/result.hpp"
#include "vo/camera/camera_model.hpp"
#include "vo/features/features.hpp"
#include "vo/features/features_config.hpp"
#include "vo/map/map.hpp"
#include "vo/matching/descriptor_matcher.hpp"
#include "vo/matching/guided_matcher.hpp"

namespace kuupvo::vo {

struct Track {
    cv::Point2f pixel;  ///< in the newest frame
    cv::Point2f flow;   ///< its move into the newest frame [px]; zero in the frame it was born
    Eigen::Vector3d bearing = Eigen::Vector3d::UnitZ();  ///< unit bearing in the newest frame
    int age = 0;                                         ///< frames it has been followed; 0 in the frame it was born
    PointId point = kNoPoint;                            ///< its map point, when it has one
    std::optional<KeyframeId> anchor;  ///< the first keyframe that saw it: one end of its triangulation
    Eigen::Vector3d anchor_bearing = Eigen::Vector3d::UnitZ();  ///< its bearing in that keyframe
    std::optional<cv::Point2f> keyframe_pixel;  ///< its pixel in the newest keyframe, when it was seen there
    Eigen::Vector3d keyframe_bearing = Eigen::Vector3d::UnitZ();  ///< and its bearing there
    bool seen_at_init_reference = false;  ///< it was seen in the reference frame of the initialisation
    Eigen::Vector3d init_bearing = Eigen::Vector3d::UnitZ();  ///< its bearing there
};

class FeatureTracks {
public:
    /// `matcher` and `matching` serve describing front-ends only; `grid` caps the tracks a cell holds when new KLT
    /// corners fill the gaps, and `min_corner_distance_px` keeps those corners off the tracked ones.
    FeatureTracks(FeatureFrontEnd& front_end, const DescriptorMatcher& matcher, const MatchingConfig& matching,
                  const CameraModel& camera, const GridConfig& grid, double min_corner_distance_px);

    /// Detection (describing front-ends), or optical flow of every track plus corners in the gaps (tracking ones),
    /// keeping at most `max_tracks` tracks (the oldest). `predicted` holds one pixel per track in the new image
    /// (non-finite where there is no prediction), or is empty; the flow starts there, and where there is none, at
    /// the track's pixel moved by its last flow (a newborn track: by the median last flow of its neighbours).
    Status find(const cv::Mat& image, int max_tracks, const std::vector<cv::Point2f>& predicted);
    /// Describing front-ends: continues tracks by matching, starts tracks from the unmatched features. `predicted`
    /// is as for find(); a track without a prediction is searched for around its pixel. Tracks that found no
    /// feature end.
    Status associate(const std::vector<cv::Point2f>& predicted);

    std::vector<Track>& tracks() { return tracks_; }
    const std::vector<Track>& tracks() const { return tracks_; }
    /// Features found in the newest image.
    int features() const { return features_found_; }
    /// Tracks continued from the frame before into the newest one.
    int continued() const { return continued_; }
    /// Ends the tracks flagged in `drop` (one flag per track).
    void remove(const std::vector<unsigned char>& drop);
    /// Forgets every track and the previous image, as at start-up.
    void clear();

private:
    bool tracking() const { return front_end_.tracker() != nullptr; }
    /// Starts a track at `pixel`; false when the camera gives it no bearing.
    bool start_track(const cv::Point2f& pixel, std::vector<Track>& into);
    Status flow(const cv::Mat& image, int max_tracks, const std::vector<cv::Point2f>& predicted);
    /// Fills cell_flow_ (`cells` cells, `cells_across` to a row) with the median last flow of the aged tracks in
    /// each cell, NaN where there are too few: once per frame, for all the newborn tracks.
    void median_flow_per_cell(int cells, int cells_across);

    FeatureFrontEnd& front_end_;
    const DescriptorMatcher& matcher_;
    GuidedMatcher guided_;
    const CameraModel& camera_;
    GridConfig grid_;
    double min_corner_distance_px_;
    std::vector<Track> tracks_;
    cv::Mat descriptors_;  // describing front-ends: row i describes tracks_[i]
    int features_found_ = 0;
    int continued_ = 0;
    Features found_;
    // Buffers reused from frame to frame.
    Features track_features_;
    std::vector<cv::DMatch> matches_;
    std::vector<cv::Point2f> pixels_;
    std::vector<cv::Point2f> guesses_;
    using CellFlow = std::pair<int, cv::Point2f>;
    std::vector<CellFlow> cell_flows_;
    std::vector<cv::Point2f> cell_flow_;
    std::vector<float> flow_x_, flow_y_;
    std::vector<int> tracks_in_cell_;
    TrackedPoints flowed_;
    cv::Mat mask_;
};

}  // namespace kuupvo::vo
