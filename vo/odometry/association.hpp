#pragma once
// What differs between the pipeline's two ways of associating frames (vo.tracking.mode), behind one interface that
// vo::VisualOdometry (visual_odometry.hpp) drives once per frame:
//   keyframe_matching  each frame's descriptors matched against the reference keyframe's: for large motion
//                      between frames (KITTI's 1 m at 10 Hz); describing front-ends only.
//   feature_tracks     features followed from frame to frame (vo/tracking/feature_tracks.hpp), triangulated once
//                      their baseline suffices: for a slow rover; any front-end, KLT included.
// The pipeline owns the map, the motion history, initialisation, PnP, the keyframe decision, the bundle adjustment's
// scheduling and resets; an association supplies the pairs for initialisation, the map correspondences, the
// rotation pairs, and what a keyframe adds to the map. Its calls, in the order the pipeline makes them per frame:
//     find_features, associate                    the features and matching stages
//     start_reference                             no map and no reference yet: this frame is the reference
//     initialisation_pairs, initial_pair (each),  the two-view initialisation succeeded: the map's first points,
//       initialised, pose_accepted, initialisation_done
//     map_correspondences, then pose_inliers | rotation_only_pose, pose_accepted, pose_measured
//     keyframe_evidence, make_keyframe             the keyframe decision and what it adds to the map
//     keyframe_adjusted, forget_lost_points        after a keyframe's bundle adjustment (refine_map)
//     frame_points, frame_done                     the frame went through every stage
//     reset                                        a firewall reset
#include <cstdint>
#include <memory>
#include <optional>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "common/pose.hpp"
#include "common/result.hpp"
#include "vo/camera/camera_model.hpp"
#include "vo/features/features.hpp"
#include "vo/map/map.hpp"
#include "vo/matching/descriptor_matcher.hpp"
#include "vo/motion/rotation_estimator.hpp"
#include "vo/odometry/motion_history.hpp"
#include "vo/pipeline_config.hpp"

namespace kuupvo::vo {

/// The parts of the pipeline an association reads and writes; all outlive it.
struct OdometryContext {
    const PipelineConfig& config;
    const CameraModel& camera;  ///< of the preprocessed image
    double focal_px;
    FeatureFrontEnd& front_end;
    const DescriptorMatcher& matcher;
    RotationEstimator& rotation;
    Map& map;
    MotionHistory& motion;
};

/// Bearing pairs (reference[k], current[k]), for the two-view initialisation.
struct BearingPairs {
    const std::vector<Eigen::Vector3d>& reference;
    const std::vector<Eigen::Vector3d>& current;
};

/// The current frame's bearings to map points, for PnP, and the count the frame's result reports as its matches.
struct MapCorrespondences {
    const std::vector<Eigen::Vector3d>& points_w;
    const std::vector<Eigen::Vector3d>& bearings;
    int matches = 0;
};

struct RotationOnlyPose {
    Pose T_w_c;  ///< the reference's position, turned by the estimated rotation
    int inliers = 0;
};

/// What the keyframe rules judge, from the association's view of the frame.
struct AssociationEvidence {
    int matches = 0;                ///< matches (or continued tracks) to the keyframe; 0 counts as a failed frame
    double median_distance_px = 0;  ///< vo.keyframe.median_distance_px's measure
};

struct KeyframeOutcome {
    bool keyframe = false;                   ///< the frame became the reference
    std::optional<KeyframeId> map_keyframe;  ///< and joined the map: its bundle adjustment is owed
};

/// Where the two strategies' rules differ, beside what their calls do.
struct AssociationRules {
    /// vo.keyframe.below_peak_share applies: a frame whose inliers fell below that share of the peak since the
    /// keyframe becomes one. Tracks thin out steadily as a slow drive leaves them behind; matches to a keyframe
    /// are renewed at every keyframe and are judged by vo.keyframe.below_inliers alone.
    bool keyframe_below_peak_share = false;
    /// A rotation-only pose's step enters the recent speed (the scale after a firewall reset). Keyframe matching's
    /// rotation-only pose sits at the reference keyframe's position, so its step from the last frame is a move back
    /// to it; feature tracks leave such steps out. Which is right is open (docs/decisions.md, 2026-12-22).
    bool rotation_only_sets_speed = false;
};

class Association {
public:
    virtual ~Association() = default;

    virtual AssociationRules rules() const = 0;

    /// The features stage: detection, or the tracks followed into `image`, keeping at most `max_features`.
    /// `predicted_T_w_c` is the constant-velocity prediction of this frame's pose.
    virtual Status find_features(const cv::Mat& image, std::uint64_t sequence, const Pose& predicted_T_w_c,
                                 int max_features) = 0;
    /// The matching stage: the new features associated with the reference (nothing to do without one).
    virtual Status associate() = 0;
    /// Features in the newest frame.
    virtual int features() const = 0;

    /// No map and no reference: this frame becomes the reference of the next initialisation.
    virtual void start_reference() = 0;
    virtual BearingPairs initialisation_pairs() = 0;
    /// Pair k of initialisation_pairs() gave map point `point` (seen from the keyframe `reference` and the
    /// current one), or none.
    virtual void initial_pair(std::size_t k, KeyframeId reference, std::optional<PointId> point) = 0;
    /// The map holds its first two keyframes; `adjusted`: the bundle adjustment ran on them.
    virtual void initialised(KeyframeId reference, KeyframeId current, bool adjusted) = 0;
    /// The first pose is taken; the current frame is the reference from now on.
    virtual void initialisation_done() = 0;

    /// The current frame's map correspondences; called once per frame with a map, before the pose.
    virtual MapCorrespondences map_correspondences(const Pose& predicted_T_w_c) = 0;
    /// PnP found the pose: `inlier_mask` has one flag per correspondence.
    virtual void pose_inliers(const std::vector<unsigned char>& inlier_mask) = 0;
    /// PnP failed: the pose when the motion since the reference is a pure rotation (an in-place turn).
    virtual std::optional<RotationOnlyPose> rotation_only_pose() = 0;
    /// The frame's pose, whichever way it was found.
    virtual void pose_accepted(const Pose& T_w_c) = 0;
    /// The pose has a measured translation: the points whose baseline now suffices may be triangulated.
    virtual void pose_measured() = 0;

    /// `T_w_c` is the frame's pose when `tracked`.
    virtual AssociationEvidence keyframe_evidence(bool tracked, const Pose& T_w_c) const = 0;
    /// The frame becomes a keyframe (`rotation_only`: its pose has no measured translation).
    virtual KeyframeOutcome make_keyframe(bool rotation_only) = 0;
    /// The bundle adjustment moved the newest keyframe to `T_w_c`.
    virtual void keyframe_adjusted(const Pose& T_w_c) = 0;
    /// Points the adjustment removed, or that left the window with its oldest keyframe, are gone from the map.
    virtual void forget_lost_points() = 0;

    /// Hands over the frame's features for the annotated view, each with what became of it (PnP's verdict as it
    /// was given): swapped into `points`, not copied, as this runs on every frame.
    virtual void frame_points(std::vector<FramePoint>& points) = 0;
    /// The frame went through every stage (no error exit); `has_pose`: it has a pose.
    virtual void frame_done(bool has_pose) = 0;

    /// A firewall reset: the map is gone; the next frame starts a new initialisation.
    virtual void reset() = 0;
};

std::unique_ptr<Association> make_keyframe_matching_association(OdometryContext context);
std::unique_ptr<Association> make_feature_track_association(OdometryContext context);

}  // namespace kuupvo::vo
