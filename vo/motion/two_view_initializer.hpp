#pragma once
// Two-view initialisation of a monocular map: from bearing pairs between a reference keyframe and the current frame,
// fits an essential matrix (5-point RANSAC) and a homography (for near-planar ground), chooses one by their scores
// (ORB-SLAM's S_H / (S_H + S_E) ratio), recovers the relative pose with cheirality checks and triangulates the inliers;
// where the chosen model fails its checks (an ambiguous pose, too few points in front), the other model is tried.
// It refuses to initialise when the camera has not moved: the median parallax left after the best rotation-only fit
// must exceed vo.motion.rotation.min_parallax_deg, and the points' median triangulation angle
// vo.motion.init.min_triangulation_angle_deg.
//
// Per frame while initialising:  if (init.initialise(ref, cur, result) == TwoViewOutcome::initialised) ...
// The translation of result.T_cur_ref has unit length: the map's scale is the first baseline.
#include <string_view>
#include <vector>

#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>

#include "common/pose.hpp"
#include "vo/map/map.hpp"
#include "vo/motion/motion_config.hpp"
#include "vo/motion/rotation_estimator.hpp"

namespace kuupvo::vo {

enum class TwoViewOutcome {
    initialised,
    too_few_matches,      ///< fewer pairs than vo.motion.init.min_matches
    not_enough_parallax,  ///< a rotation explains the pairs, or the points triangulate at too small an angle
    no_model,             ///< neither E nor H fits, or the chosen one explains too small a share of the pairs
    ambiguous_pose,       ///< two pose candidates explain the points about equally well
    too_few_points,       ///< too few points triangulate in front of both cameras
};

std::string_view outcome_name(TwoViewOutcome outcome);

enum class TwoViewModel { none, essential, homography };

struct TwoViewResult {
    TwoViewOutcome outcome = TwoViewOutcome::too_few_matches;
    TwoViewModel model = TwoViewModel::none;
    Pose T_cur_ref;                             ///< reference camera -> current camera, |t| = 1 when initialised
    double parallax_deg = 0;                    ///< median de-rotated parallax of all pairs [deg]
    double homography_score_ratio = 0;          ///< S_H / (S_H + S_E)
    int model_inliers = 0;                      ///< inliers of the chosen model
    int triangulated = 0;                       ///< pairs with a valid point
    double median_triangulation_angle_deg = 0;  ///< median ray angle of the inliers in front of both cameras [deg]
    std::vector<Eigen::Vector3d> points_ref;    ///< per pair, the point in the reference camera frame
    std::vector<unsigned char> point_valid;     ///< per pair, 1 where points_ref holds a checked point
};

class TwoViewInitializer {
public:
    TwoViewInitializer(const MotionConfig& config, double focal_px);

    TwoViewOutcome initialise(const std::vector<Eigen::Vector3d>& bearings_ref,
                              const std::vector<Eigen::Vector3d>& bearings_cur, TwoViewResult& out);

private:
    struct Candidate {
        Pose T_cur_ref;
        int good = 0;
    };
    /// Triangulates the model's inliers for one pose candidate; fills the result's points when `keep` is true.
    int count_good_points(const Pose& T_cur_ref, const std::vector<Eigen::Vector3d>& bearings_ref,
                          const std::vector<Eigen::Vector3d>& bearings_cur, const std::vector<unsigned char>& inliers,
                          TwoViewResult* keep);
    /// Pose candidates of model `M` (E or H) with its RANSAC inlier mask, the best one triangulated and refined.
    TwoViewOutcome from_model(TwoViewModel model, const Eigen::Matrix3d& M, const cv::Mat& model_mask,
                              const std::vector<Eigen::Vector3d>& bearings_ref,
                              const std::vector<Eigen::Vector3d>& bearings_cur, TwoViewResult& out);
    /// The best candidate, or null when it is ambiguous.
    const Candidate* choose(const std::vector<Candidate>& sorted_by_good) const;
    /// Joint refinement of the pose and the points of `out`.
    void refine(const std::vector<Eigen::Vector3d>& bearings_ref, const std::vector<Eigen::Vector3d>& bearings_cur,
                TwoViewResult& out);

    MotionConfig config_;
    double focal_px_;
    RotationEstimator rotation_;
    RotationEstimate rotation_estimate_;
    std::vector<int> fit_index_;  // pair index of each point handed to OpenCV
    std::vector<cv::Point2d> fit_ref_, fit_cur_;
    std::vector<unsigned char> essential_inliers_, homography_inliers_;
    std::vector<double> angles_;
    Map map_{2};  // scratch map of the two-view refinement
    std::vector<PointId> point_of_pair_;
};

}  // namespace kuupvo::vo
