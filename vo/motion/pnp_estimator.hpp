#pragma once
// Tracking: the camera pose from map points and their bearings in the current frame. Gauss-Newton with a Huber
// weight on the angular reprojection error of every correspondence, which holds for any field of view, refines the
// predicted pose; where too few pairs agree with it, PnP RANSAC (EPnP hypotheses on normalised coordinates, so only
// bearings in front of the camera take part) gives another start. Inliers are the pairs within
// vo.motion.pnp.ransac_threshold_px afterwards.
//
// Per frame:  if (pnp.estimate(points_w, bearings, &T_c_w_predicted, result)) T_w_c = result.T_c_w.inverse();
// points_w[i] is seen along bearings[i]. The result's buffers and the estimator's own are reused between frames.
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/types.hpp>

#include "common/pose.hpp"
#include "vo/motion/motion_config.hpp"

namespace kuupvo::vo {

struct PnpResult {
    bool ok = false;
    Pose T_c_w;  ///< world -> current camera
    int inliers = 0;
    std::vector<unsigned char> inlier_mask;  ///< per correspondence
    double rms_error_px = 0;                 ///< RMS angular error of the inliers, times the focal length [px]
    bool ransac = false;                     ///< RANSAC ran: there was no prediction, or too few pairs agreed with it
};

class PnpEstimator {
public:
    PnpEstimator(const PnpConfig& config, double focal_px);

    /// `prior` (may be null) is refined first; when it holds vo.motion.pnp.prior_min_inlier_ratio of the pairs it
    /// is the result, otherwise it seeds RANSAC and is the other start of the refinement.
    bool estimate(const std::vector<Eigen::Vector3d>& points_w, const std::vector<Eigen::Vector3d>& bearings,
                  const Pose* prior, PnpResult& out);

    /// Gauss-Newton on the angular error of the selected pairs (all when `use` is empty), Huber-weighted.
    void refine(const std::vector<Eigen::Vector3d>& points_w, const std::vector<Eigen::Vector3d>& bearings,
                const std::vector<unsigned char>& use, Pose& T_c_w) const;

private:
    /// Marks the pairs whose angular error is below `widen` times the threshold; returns how many.
    int classify(const std::vector<Eigen::Vector3d>& points_w, const std::vector<Eigen::Vector3d>& bearings,
                 const Pose& T_c_w, double widen, PnpResult& out) const;
    /// Refines T_c_w from a start pose, narrowing the inlier threshold from `widest` times the configured one;
    /// returns the final inlier count.
    int refine_from(const std::vector<Eigen::Vector3d>& points_w, const std::vector<Eigen::Vector3d>& bearings,
                    double widest, Pose& T_c_w, PnpResult& out);

    PnpConfig config_;
    double focal_px_;
    std::vector<int> fit_index_;
    std::vector<cv::Point3d> fit_points_;
    std::vector<cv::Point2d> fit_image_;
    std::vector<int> ransac_inliers_;
    std::vector<unsigned char> fit_mask_;
    PnpResult candidate_;
};

}  // namespace kuupvo::vo
