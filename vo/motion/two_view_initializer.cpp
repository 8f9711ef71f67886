#include "vo/motion/two_view_initializer.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include "vo/map/local_bundle_adjustment.hpp"
#include "vo/motion/bearing_geometry.hpp"

namespace kuupvo::vo {
namespace {

// chi-square 95% quantiles for one and two degrees of freedom: the truncation of the model scores.
constexpr double kChi2OneDof = 3.841;
constexpr double kChi2TwoDof = 5.991;

Eigen::Vector3d homogeneous(const cv::Point2d& p) { return {p.x, p.y, 1.0}; }

/// ORB-SLAM-style truncated score of an essential matrix: per pair, the Sampson error in units of sigma^2 (a
/// chi-square of one degree of freedom for inliers) subtracted from its 95% quantile.
double essential_score(const Eigen::Matrix3d& E, const std::vector<cv::Point2d>& ref,
                       const std::vector<cv::Point2d>& cur, double inv_sigma_sq) {
    double score = 0;
    for (std::size_t i = 0; i < ref.size(); ++i) {
        const Eigen::Vector3d x1 = homogeneous(ref[i]), x2 = homogeneous(cur[i]);
        const Eigen::Vector3d line2 = E * x1, line1 = E.transpose() * x2;
        const double algebraic = x2.dot(line2);
        const double gradient_sq =
            line2.x() * line2.x() + line2.y() * line2.y() + line1.x() * line1.x() + line1.y() * line1.y();
        if (gradient_sq <= 0) continue;
        const double error = algebraic * algebraic / gradient_sq * inv_sigma_sq;
        if (error < kChi2OneDof) score += kChi2OneDof - error;
    }
    return score;
}

/// The same for a homography: the symmetric transfer error, halved twice (each transfer carries the noise of both
/// images, and there are two transfers), is about a chi-square of two degrees of freedom for inliers.
double homography_score(const Eigen::Matrix3d& H, const std::vector<cv::Point2d>& ref,
                        const std::vector<cv::Point2d>& cur, double inv_sigma_sq) {
    const Eigen::Matrix3d H_inv = H.inverse();
    double score = 0;
    for (std::size_t i = 0; i < ref.size(); ++i) {
        const Eigen::Vector3d x1 = homogeneous(ref[i]), x2 = homogeneous(cur[i]);
        const Eigen::Vector3d to_cur = H * x1, to_ref = H_inv * x2;
        if (std::abs(to_cur.z()) < 1e-12 || std::abs(to_ref.z()) < 1e-12) continue;
        const double transfer_sq =
            (to_cur.hnormalized() - x2.head<2>()).squaredNorm() + (to_ref.hnormalized() - x1.head<2>()).squaredNorm();
        const double error = 0.25 * transfer_sq * inv_sigma_sq;
        if (error < kChi2TwoDof) score += kChi2TwoDof - error;
    }
    return score;
}

Eigen::Matrix3d to_eigen(const cv::Mat& m) {
    Eigen::Matrix3d out;
    cv::cv2eigen(m, out);
    return out;
}

}  // namespace

std::string_view outcome_name(TwoViewOutcome outcome) {
    switch (outcome) {
        case TwoViewOutcome::initialised: return "initialised";
        case TwoViewOutcome::too_few_matches: return "too few matches";
        case TwoViewOutcome::not_enough_parallax: return "not enough parallax";
        case TwoViewOutcome::no_model: return "no model";
        case TwoViewOutcome::ambiguous_pose: return "ambiguous pose";
        case TwoViewOutcome::too_few_points: return "too few points";
    }
    return "?";
}

TwoViewInitializer::TwoViewInitializer(const MotionConfig& config, double focal_px)
    : config_(config), focal_px_(focal_px), rotation_(config.rotation, focal_px) {}

int TwoViewInitializer::count_good_points(const Pose& T_cur_ref, const std::vector<Eigen::Vector3d>& bearings_ref,
                                          const std::vector<Eigen::Vector3d>& bearings_cur,
                                          const std::vector<unsigned char>& inliers, TwoViewResult* keep) {
    const Pose T_ref_ref;  // the reference camera is the frame the points are expressed in
    const Pose T_ref_cur = T_cur_ref.inverse();
    int good = 0;
    if (keep) angles_.clear();
    for (std::size_t i = 0; i < bearings_ref.size(); ++i) {
        if (!inliers[i]) continue;
        const TriangulatedPoint p =
            triangulate(T_ref_ref, T_ref_cur, bearings_ref[i], bearings_cur[i], config_.triangulation, focal_px_);
        // A low ray angle is no sign of a wrong pose (distant points have it under any motion): count those too, so
        // that the candidate with points in front of both cameras wins; only checked points are kept.
        const bool in_front = p.check == TriangulationCheck::ok || p.check == TriangulationCheck::low_angle;
        good += in_front ? 1 : 0;
        if (!keep) continue;
        // Inliers behind a camera count as no parallax: for a camera that has not moved, half of the noisy pairs
        // triangulate behind it, and leaving them out would let a few far-off outliers set the median.
        angles_.push_back(in_front ? p.ray_angle_rad : 0.0);
        if (p.check == TriangulationCheck::ok) {
            keep->points_ref[i] = p.p_w;
            keep->point_valid[i] = 1;
        }
    }
    return good;
}

const TwoViewInitializer::Candidate* TwoViewInitializer::choose(const std::vector<Candidate>& sorted) const {
    const double ambiguous_good = config_.init.ambiguity_ratio * sorted[0].good;
    if (sorted.size() < 2 || sorted[1].good <= ambiguous_good) return &sorted[0];
    // Two candidates explain the points about equally well: the twofold ambiguity of a homography of a plane. The
    // rotation-only fit, which far points dominate, is close to the true rotation; take the candidate nearest to it
    // when it is clearly nearer than every other rival.
    std::vector<std::pair<double, const Candidate*>> rivals;
    for (const Candidate& c : sorted)
        if (c.good > ambiguous_good || &c == &sorted[0])
            rivals.emplace_back(
                Eigen::AngleAxisd(rotation_estimate_.R_cur_ref.transpose() * c.T_cur_ref.rotation_matrix()).angle(),
                &c);
    std::sort(rivals.begin(), rivals.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    const double nearest = rivals[0].first, next = rivals[1].first;
    const bool clear = next > 2.0 * nearest && next - nearest > deg_to_rad(2.0);
    return clear ? rivals[0].second : nullptr;
}

void TwoViewInitializer::refine(const std::vector<Eigen::Vector3d>& bearings_ref,
                                const std::vector<Eigen::Vector3d>& bearings_cur, TwoViewResult& out) {
    // Two-view bundle adjustment: the minimal-sample pose and the midpoints carry the noise of a few pairs; all
    // inliers together pin them down. The reference camera is fixed; the scale is set back to |t| = 1 afterwards.
    map_.clear();
    const KeyframeId ref = map_.add_keyframe(Pose());
    const KeyframeId cur = map_.add_keyframe(out.T_cur_ref.inverse());
    point_of_pair_.assign(out.point_valid.size(), 0);
    for (std::size_t i = 0; i < out.point_valid.size(); ++i) {
        if (!out.point_valid[i]) continue;
        const PointId id = map_.add_point(out.points_ref[i]);
        map_.add_observation(id, ref, bearings_ref[i]);
        map_.add_observation(id, cur, bearings_cur[i]);
        point_of_pair_[i] = id;
    }
    BundleAdjustmentConfig ba;
    ba.window_keyframes = 2;
    ba.fixed_keyframes = 1;
    ba.hold_window_scale = false;  // the scale is free here: it is set back to a unit baseline below
    ba.max_iterations = 20;
    ba.outlier_px = config_.triangulation.max_error_px;
    const auto report = adjust_local_window(map_, ba, focal_px_);
    if (!report.ok()) return;  // keep the unrefined, already checked solution
    const Pose T_ref_cur = map_.keyframe(cur)->T_w_c;
    const double baseline = T_ref_cur.translation().norm();
    if (baseline < 1e-9) return;
    const double to_unit = 1.0 / baseline;
    out.T_cur_ref = Pose(T_ref_cur.rotation(), T_ref_cur.translation() * to_unit).inverse();
    for (std::size_t i = 0; i < out.point_valid.size(); ++i) {
        if (!out.point_valid[i]) continue;
        const MapPoint* p = map_.point(point_of_pair_[i]);
        if (!p || p->observations.size() < 2) {
            out.point_valid[i] = 0;
            continue;
        }
        out.points_ref[i] = p->p_w * to_unit;
    }
}

TwoViewOutcome TwoViewInitializer::initialise(const std::vector<Eigen::Vector3d>& bearings_ref,
                                              const std::vector<Eigen::Vector3d>& bearings_cur, TwoViewResult& out) {
    const TwoViewConfig& cfg = config_.init;
    const std::size_t n = std::min(bearings_ref.size(), bearings_cur.size());
    // Reset field by field so that the point buffers keep their capacity from frame to frame.
    out.model = TwoViewModel::none;
    out.T_cur_ref = Pose();
    out.parallax_deg = out.homography_score_ratio = out.median_triangulation_angle_deg = 0;
    out.model_inliers = out.triangulated = 0;
    out.points_ref.assign(n, Eigen::Vector3d::Zero());
    out.point_valid.assign(n, 0);
    auto finish = [&out](TwoViewOutcome outcome) {
        out.outcome = outcome;
        return outcome;
    };
    if (static_cast<int>(n) < cfg.min_matches) return finish(TwoViewOutcome::too_few_matches);

    // A camera that only turned (or stood still) has no baseline, whatever E would say about the noise.
    rotation_.estimate(bearings_ref, bearings_cur, rotation_estimate_);
    out.parallax_deg = rotation_estimate_.median_parallax_deg;
    if (rotation_.is_rotation_only(rotation_estimate_)) return finish(TwoViewOutcome::not_enough_parallax);

    // E and H are fitted on normalised image coordinates, which only bearings well in front of the camera have.
    const double min_z = std::cos(deg_to_rad(cfg.max_off_axis_deg));
    fit_index_.clear();
    fit_ref_.clear();
    fit_cur_.clear();
    for (std::size_t i = 0; i < n; ++i) {
        const Eigen::Vector3d a = bearings_ref[i].normalized(), b = bearings_cur[i].normalized();
        if (a.z() < min_z || b.z() < min_z) continue;
        fit_index_.push_back(static_cast<int>(i));
        fit_ref_.emplace_back(a.x() / a.z(), a.y() / a.z());
        fit_cur_.emplace_back(b.x() / b.z(), b.y() / b.z());
    }
    if (static_cast<int>(fit_index_.size()) < cfg.min_matches) return finish(TwoViewOutcome::too_few_matches);

    const double threshold = cfg.ransac_threshold_px / focal_px_;
    const double inv_sigma_sq = focal_px_ * focal_px_ / (cfg.pixel_sigma * cfg.pixel_sigma);
    cv::Mat essential_mask, homography_mask;
    const cv::Mat essentials =
        cv::findEssentialMat(fit_ref_, fit_cur_, 1.0, cv::Point2d(0, 0), cv::RANSAC, cfg.ransac_confidence, threshold,
                             cfg.ransac_max_iterations, essential_mask);
    const cv::Mat homography = cv::findHomography(fit_ref_, fit_cur_, cv::RANSAC, threshold, homography_mask,
                                                  cfg.ransac_max_iterations, cfg.ransac_confidence);

    // The 5-point solver may return several essential matrices stacked; the best scoring one is kept.
    Eigen::Matrix3d E = Eigen::Matrix3d::Zero();
    double score_e = 0;
    for (int row = 0; row + 3 <= essentials.rows; row += 3) {
        const Eigen::Matrix3d candidate = to_eigen(essentials.rowRange(row, row + 3));
        const double score = essential_score(candidate, fit_ref_, fit_cur_, inv_sigma_sq);
        if (score > score_e) {
            score_e = score;
            E = candidate;
        }
    }
    Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
    double score_h = 0;
    if (!homography.empty()) {
        H = to_eigen(homography);
        score_h = homography_score(H, fit_ref_, fit_cur_, inv_sigma_sq);
    }
    if (score_e <= 0 && score_h <= 0) return finish(TwoViewOutcome::no_model);
    out.homography_score_ratio = score_h / (score_h + score_e);
    const bool homography_first = out.homography_score_ratio > cfg.homography_ratio;
    const TwoViewOutcome first =
        homography_first ? from_model(TwoViewModel::homography, H, homography_mask, bearings_ref, bearings_cur, out)
                         : from_model(TwoViewModel::essential, E, essential_mask, bearings_ref, bearings_cur, out);
    if (first == TwoViewOutcome::initialised) return finish(first);
    // The scores pick the model that fits better, not the one whose pose is clear: on a road, near-planar but with
    // kerbs and cars beside it, the homography may win by a little and still leave its twofold ambiguity, while the
    // essential matrix of the same pairs has one pose in front of the cameras (KITTI). The other model gets its
    // chance, under the same checks; where it fails too, the preferred model's outcome is the one reported. A
    // homography_ratio of 1 keeps the homography out altogether.
    const bool other_fits = homography_first ? score_e > 0 : score_h > 0 && cfg.homography_ratio < 1.0;
    if (other_fits) {
        const TwoViewResult preferred = out;
        const TwoViewOutcome second =
            homography_first
                ? from_model(TwoViewModel::essential, E, essential_mask, bearings_ref, bearings_cur, out)
                : from_model(TwoViewModel::homography, H, homography_mask, bearings_ref, bearings_cur, out);
        if (second == TwoViewOutcome::initialised) return finish(second);
        out = preferred;
    }
    return finish(first);
}

TwoViewOutcome TwoViewInitializer::from_model(TwoViewModel model, const Eigen::Matrix3d& M, const cv::Mat& model_mask,
                                              const std::vector<Eigen::Vector3d>& bearings_ref,
                                              const std::vector<Eigen::Vector3d>& bearings_cur, TwoViewResult& out) {
    const TwoViewConfig& cfg = config_.init;
    const std::size_t n = out.points_ref.size();
    out.model = model;
    out.T_cur_ref = Pose();
    out.model_inliers = out.triangulated = 0;
    out.median_triangulation_angle_deg = 0;
    std::fill(out.points_ref.begin(), out.points_ref.end(), Eigen::Vector3d::Zero());
    std::fill(out.point_valid.begin(), out.point_valid.end(), 0);

    // Inliers of the model, as a per-pair mask.
    std::vector<unsigned char>& inliers = model == TwoViewModel::homography ? homography_inliers_ : essential_inliers_;
    inliers.assign(n, 0);
    for (std::size_t k = 0; k < fit_index_.size(); ++k)
        if (model_mask.at<unsigned char>(static_cast<int>(k))) inliers[static_cast<std::size_t>(fit_index_[k])] = 1;
    out.model_inliers = static_cast<int>(std::count(inliers.begin(), inliers.end(), 1));
    if (out.model_inliers < cfg.min_triangulated) return TwoViewOutcome::too_few_points;
    // A model that explains only a small share of the pairs is more likely fitted to chance alignments of wrong
    // matches (of a camera that has not moved, say) than to the scene.
    if (out.model_inliers < cfg.min_inlier_ratio * static_cast<double>(fit_index_.size()))
        return TwoViewOutcome::no_model;

    // Pose candidates: four from E, up to four from H; the one with most points in front of both cameras wins.
    std::vector<Candidate> candidates;
    if (model == TwoViewModel::essential) {
        cv::Mat R1, R2, t;
        cv::Mat E_cv;
        cv::eigen2cv(M, E_cv);
        cv::decomposeEssentialMat(E_cv, R1, R2, t);
        Eigen::Vector3d t_e;
        cv::cv2eigen(t, t_e);
        for (const cv::Mat& R : {R1, R2})
            for (double sign : {1.0, -1.0}) candidates.push_back({Pose(to_eigen(R), sign * t_e.normalized()), 0});
    } else {
        std::vector<cv::Mat> rotations, translations, normals;
        cv::Mat H_cv;
        cv::eigen2cv(M, H_cv);
        cv::decomposeHomographyMat(H_cv, cv::Mat::eye(3, 3, CV_64F), rotations, translations, normals);
        for (std::size_t k = 0; k < rotations.size(); ++k) {
            Eigen::Vector3d t_h;
            cv::cv2eigen(translations[k], t_h);
            // |t| is the baseline over the plane's distance, about the parallax of the plane's points: below the
            // parallax threshold this is a rotation (or no motion) whose noise made up a direction.
            if (t_h.norm() < deg_to_rad(config_.rotation.min_parallax_deg)) continue;
            candidates.push_back({Pose(to_eigen(rotations[k]), t_h.normalized()), 0});
        }
    }
    for (Candidate& c : candidates)
        c.good = count_good_points(c.T_cur_ref, bearings_ref, bearings_cur, inliers, nullptr);
    std::sort(candidates.begin(), candidates.end(),
              [](const Candidate& a, const Candidate& b) { return a.good > b.good; });
    if (candidates.empty() || candidates[0].good < cfg.min_triangulated) return TwoViewOutcome::too_few_points;
    const Candidate* chosen = choose(candidates);
    if (!chosen) return TwoViewOutcome::ambiguous_pose;

    out.T_cur_ref = chosen->T_cur_ref;
    count_good_points(out.T_cur_ref, bearings_ref, bearings_cur, inliers, &out);
    refine(bearings_ref, bearings_cur, out);
    out.triangulated = static_cast<int>(std::count(out.point_valid.begin(), out.point_valid.end(), 1));
    out.median_triangulation_angle_deg = rad_to_deg(median_in_place(angles_));
    if (out.triangulated < cfg.min_triangulated) return TwoViewOutcome::too_few_points;
    if (out.median_triangulation_angle_deg < cfg.min_triangulation_angle_deg)
        return TwoViewOutcome::not_enough_parallax;
    return TwoViewOutcome::initialised;
}

}  // namespace kuupvo::vo
