// vo.tracking.mode "keyframe_matching": keyframe-based monocular VO. Each frame's features are matched against the
// reference keyframe's:
//   - before a map exists, the pairs go to the two-view initialiser (E or H, with the parallax checks);
//   - with a map, the reference features that carry map points give PnP correspondences; when that fails and the
//     pairs show no baseline (an in-place turn), the rotation alone is estimated and the map is kept;
//   - the keyframe policy decides when the frame becomes the new reference: with a baseline it joins the map, the
//     unmapped pairs are triangulated (from the earliest keyframe each was matched in since) and the local window is
//     bundle-adjusted; during a turn it only becomes the new reference, carrying its map points on, so that no
//     point is triangulated without baseline.
// A firewall reset drops the map and initialises again from the last good pose, at the recent speed as the scale.
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <unordered_set>

#include "vo/features/front_end_factory.hpp"
#include "vo/map/local_bundle_adjustment.hpp"
#include "vo/map/map.hpp"
#include "vo/matching/descriptor_matcher.hpp"
#include "vo/matching/guided_matcher.hpp"
#include "vo/motion/bearing_geometry.hpp"
#include "vo/motion/pnp_estimator.hpp"
#include "vo/motion/rotation_estimator.hpp"
#include "vo/motion/two_view_initializer.hpp"
#include "vo/odometry/motion_history.hpp"
#include "vo/odometry/odometries.hpp"
#include "vo/preprocess/preprocessor.hpp"

namespace kuupvo::vo {

namespace {

constexpr PointId kNoPoint = std::numeric_limits<PointId>::max();

/// A map keyframe's view of a feature that has no map point yet, and its bearing there.
struct Sighting {
    KeyframeId keyframe = 0;
    Eigen::Vector3d bearing = Eigen::Vector3d::UnitZ();
};

/// One frame's features with their bearings and, for a reference frame, the map point each one observes.
struct ViewFeatures {
    Features features;
    std::vector<Eigen::Vector3d> bearings;  ///< unit bearing per keypoint (valid[i] says whether it has one)
    std::vector<unsigned char> valid;
    std::vector<PointId> points;            ///< map point per keypoint, kNoPoint when none
    /// Per keypoint without a point: the earliest map keyframe that saw it, when it was matched from keyframe to
    /// keyframe since then without the baseline to be triangulated.
    std::vector<std::optional<Sighting>> first_sighting;
    Pose T_w_c;
    std::uint64_t sequence = 0;
    std::optional<KeyframeId> map_keyframe;  ///< set when this frame is a keyframe of the map
};

/// The matched pairs between the reference and the current frame, with valid bearings on both sides.
struct Pairs {
    std::vector<int> reference_index, current_index;
    std::vector<Eigen::Vector3d> reference_bearings, current_bearings;
    void clear() {
        reference_index.clear();
        current_index.clear();
        reference_bearings.clear();
        current_bearings.clear();
    }
    int size() const { return static_cast<int>(reference_index.size()); }
};

class KeyframeVisualOdometry final : public Pipeline {
public:
    KeyframeVisualOdometry(const PipelineConfig& config, Preprocessor preprocessor,
                           std::unique_ptr<FeatureFrontEnd> front_end, DescriptorMatcher matcher, StageClock clock)
        : config_(config),
          preprocessor_(std::move(preprocessor)),
          camera_(preprocessor_.output_camera()),
          focal_px_(camera_.calibration().fx),
          front_end_(std::move(front_end)),
          matcher_(std::move(matcher)),
          guided_(config.matching),
          initializer_(config.motion, focal_px_),
          pnp_(config.motion.pnp, focal_px_),
          rotation_(config.motion.rotation, focal_px_),
          policy_(config.keyframe),
          map_(config.ba.window_keyframes),
          clock_(std::move(clock)) {}

    const Odometry& process(const Frame& frame) override;
    void defer_map_refinement(bool deferred) override { defer_map_refinement_ = deferred; }
    Result<bool> refine_map() override;
    void reset() override { firewall_reset(); }
    void set_load_level(int level, int max_level) override {
        const double share = feature_share_at_load_level(level, max_level);
        front_end_->set_max_features(std::max(1, static_cast<int>(std::lround(config_.features.max_features * share))));
    }
    const std::string& last_error() const override { return error_; }

private:
    double elapsed_ms(std::int64_t& since) const {
        const std::int64_t now = clock_();
        const double ms = static_cast<double>(now - since) * 1e-6;
        since = now;
        return ms;
    }
    void compute_bearings(ViewFeatures& view) const;
    void collect_pairs();
    void try_initialise();
    void track();
    void make_map_keyframe();
    void carry_reference_forward(const std::vector<unsigned char>& keep_point_of_pair);
    void collect_map_correspondences(const Pose& predicted_T_w_c);
    void remember_descriptor(PointId id, int feature);
    /// The window's bundle adjustment; the reference takes its keyframe's adjusted pose.
    Status bundle_adjust();
    void start_over_from(ViewFeatures& view);
    void firewall_reset();
    void accept_pose(const Pose& T_w_c);
    /// Median distance of the matches to the keyframe [px], without the rotation since the keyframe when the
    /// frame was tracked and vo.keyframe.median_distance_without_rotation is set.
    double median_pixel_distance(bool tracked) const;

    PipelineConfig config_;
    Preprocessor preprocessor_;
    CameraModel camera_;
    double focal_px_;
    std::unique_ptr<FeatureFrontEnd> front_end_;
    DescriptorMatcher matcher_;
    GuidedMatcher guided_;
    TwoViewInitializer initializer_;
    PnpEstimator pnp_;
    RotationEstimator rotation_;
    KeyframePolicy policy_;
    Map map_;
    StageClock clock_;

    cv::Mat image_;
    ViewFeatures reference_, current_;
    bool has_reference_ = false;
    bool map_ready_ = false;
    bool first_frame_ = true;
    MotionHistory motion_;
    std::vector<cv::DMatch> matches_;
    Pairs pairs_;
    TwoViewResult two_view_;
    RotationEstimate rotation_estimate_;
    PnpResult pnp_result_;
    std::vector<Eigen::Vector3d> pnp_points_, pnp_bearings_;
    std::vector<PointId> pnp_point_ids_;
    std::vector<int> pnp_feature_;                 // current feature of each PnP correspondence
    std::unordered_map<PointId, cv::Mat> point_descriptors_;  // the newest descriptor of each map point
    std::vector<PointId> guided_ids_;
    std::vector<cv::Point2f> guided_predicted_;
    cv::Mat guided_descriptors_;
    std::vector<cv::DMatch> guided_matches_;
    std::uint32_t resets_ = 0;
    bool defer_map_refinement_ = false;
    bool unrefined_keyframe_ = false;  // the reference is a new map keyframe that refine_map() has not seen yet
    Odometry odometry_;
    std::string error_;
};

void KeyframeVisualOdometry::compute_bearings(ViewFeatures& view) const {
    const auto& keypoints = view.features.keypoints;
    view.bearings.resize(keypoints.size());
    view.valid.assign(keypoints.size(), 0);
    view.points.assign(keypoints.size(), kNoPoint);
    view.first_sighting.assign(keypoints.size(), std::nullopt);
    for (std::size_t i = 0; i < keypoints.size(); ++i) {
        if (auto bearing = camera_.unproject(Eigen::Vector2d(keypoints[i].pt.x, keypoints[i].pt.y))) {
            view.bearings[i] = *bearing;
            view.valid[i] = 1;
        }
    }
}

void KeyframeVisualOdometry::collect_pairs() {
    pairs_.clear();
    for (const cv::DMatch& m : matches_) {
        if (!reference_.valid[m.queryIdx] || !current_.valid[m.trainIdx]) continue;
        pairs_.reference_index.push_back(m.queryIdx);
        pairs_.current_index.push_back(m.trainIdx);
        pairs_.reference_bearings.push_back(reference_.bearings[m.queryIdx]);
        pairs_.current_bearings.push_back(current_.bearings[m.trainIdx]);
    }
}

double KeyframeVisualOdometry::median_pixel_distance(bool tracked) const {
    std::vector<double> distances;
    distances.reserve(pairs_.reference_index.size());
    if (tracked && config_.keyframe.median_distance_without_rotation) {
        const Eigen::Matrix3d R_cur_ref =
            odometry_.T_w_c.rotation_matrix().transpose() * reference_.T_w_c.rotation_matrix();
        for (int k = 0; k < pairs_.size(); ++k)
            distances.push_back(derotated_distance_px(R_cur_ref, pairs_.reference_bearings[k],
                                                      pairs_.current_bearings[k], focal_px_));
        return median_in_place(distances);
    }
    for (int k = 0; k < pairs_.size(); ++k) {
        const cv::Point2f d = reference_.features.keypoints[pairs_.reference_index[k]].pt -
                              current_.features.keypoints[pairs_.current_index[k]].pt;
        distances.push_back(std::hypot(d.x, d.y));
    }
    return median_in_place(distances);
}

void KeyframeVisualOdometry::accept_pose(const Pose& T_w_c) {
    motion_.accept(T_w_c, current_.sequence);
    current_.T_w_c = T_w_c;
    odometry_.T_w_c = T_w_c;
    odometry_.has_pose = true;
    odometry_.state = TrackingState::tracking;
}

void KeyframeVisualOdometry::start_over_from(ViewFeatures& view) {
    std::swap(reference_, view);
    reference_.T_w_c = motion_.last_good_T_w_c();
    reference_.map_keyframe.reset();
    std::fill(reference_.points.begin(), reference_.points.end(), kNoPoint);
    std::fill(reference_.first_sighting.begin(), reference_.first_sighting.end(), std::nullopt);
    has_reference_ = true;
}

void KeyframeVisualOdometry::firewall_reset() {
    map_.clear();
    unrefined_keyframe_ = false;
    point_descriptors_.clear();
    map_ready_ = false;
    policy_.reset();
    motion_.stop();
    ++resets_;
    // The next frame becomes the reference of a new initialisation from the last good pose.
    has_reference_ = false;
}

void KeyframeVisualOdometry::try_initialise() {
    odometry_.matches = pairs_.size();
    if (pairs_.size() < config_.motion.init.min_matches) {
        // The view has changed too much for this reference: start initialising from the current frame.
        error_ = "initialising: " + std::to_string(pairs_.size()) + " matches to the reference, fewer than " +
                 std::to_string(config_.motion.init.min_matches) + "; the current frame becomes the reference";
        start_over_from(current_);
        return;
    }
    const TwoViewOutcome outcome =
        initializer_.initialise(pairs_.reference_bearings, pairs_.current_bearings, two_view_);
    if (outcome != TwoViewOutcome::initialised) {
        error_ = "initialising: " + std::string(outcome_name(outcome));
        return;
    }
    // The two-view baseline has unit length; after a reset the recent speed keeps the scale of the trajectory.
    const double frames = static_cast<double>(std::max<std::uint64_t>(1, current_.sequence - reference_.sequence));
    const double scale = motion_.baseline_over(frames);
    const Pose T_cur_ref(two_view_.T_cur_ref.rotation(), two_view_.T_cur_ref.translation() * scale);
    const Pose T_w_cur = reference_.T_w_c * T_cur_ref.inverse();

    reference_.map_keyframe = map_.add_keyframe(reference_.T_w_c);
    current_.map_keyframe = map_.add_keyframe(T_w_cur);
    for (int k = 0; k < pairs_.size(); ++k) {
        if (!two_view_.point_valid[k]) {
            current_.first_sighting[pairs_.current_index[k]] =
                Sighting{*reference_.map_keyframe, pairs_.reference_bearings[k]};
            continue;
        }
        const PointId id = map_.add_point(reference_.T_w_c * (two_view_.points_ref[k] * scale));
        map_.add_observation(id, *reference_.map_keyframe, pairs_.reference_bearings[k]);
        map_.add_observation(id, *current_.map_keyframe, pairs_.current_bearings[k]);
        reference_.points[pairs_.reference_index[k]] = id;
        current_.points[pairs_.current_index[k]] = id;
        remember_descriptor(id, pairs_.current_index[k]);
    }
    map_ready_ = true;
    odometry_.inliers = two_view_.triangulated;
    odometry_.keyframe = true;
    odometry_.keyframe_rule = KeyframeRule::initialisation;
    // The initialisation's adjustment runs at once: the first pose is worth waiting for, and it happens once.
    if (auto adjusted = bundle_adjust(); !adjusted) error_ = adjusted.message();
    const Keyframe* adjusted = map_.keyframe(*current_.map_keyframe);
    accept_pose(adjusted != nullptr ? adjusted->T_w_c : T_w_cur);
    policy_.reset();
    std::swap(reference_, current_);
    error_.clear();
}

Status KeyframeVisualOdometry::bundle_adjust() {
    if (!config_.ba.enabled) return {};
    auto report = adjust_local_window(map_, config_.ba, focal_px_);
    if (!report) return make_error("local bundle adjustment: " + report.message());
    if (reference_.map_keyframe) {
        if (const Keyframe* kf = map_.keyframe(*reference_.map_keyframe)) reference_.T_w_c = kf->T_w_c;
    }
    return {};
}

Result<bool> KeyframeVisualOdometry::refine_map() {
    if (!unrefined_keyframe_) return false;
    unrefined_keyframe_ = false;
    // The keyframe that make_map_keyframe() made is the reference now.
    const Status adjusted = bundle_adjust();
    if (adjusted && config_.ba.enabled) motion_.correct(reference_.T_w_c);
    // Points removed by the adjustment or gone with the oldest keyframe no longer belong to the reference.
    for (PointId& id : reference_.points) {
        if (id != kNoPoint && map_.point(id) == nullptr) id = kNoPoint;
    }
    for (auto it = point_descriptors_.begin(); it != point_descriptors_.end();) {
        it = map_.point(it->first) == nullptr ? point_descriptors_.erase(it) : std::next(it);
    }
    if (!adjusted) return adjusted.error();
    return config_.ba.enabled;
}

void KeyframeVisualOdometry::carry_reference_forward(const std::vector<unsigned char>& keep_point_of_pair) {
    for (int k = 0; k < pairs_.size(); ++k) {
        const PointId id = reference_.points[pairs_.reference_index[k]];
        if (keep_point_of_pair[k] && id != kNoPoint && map_.point(id) != nullptr) {
            current_.points[pairs_.current_index[k]] = id;
        }
    }
}

void KeyframeVisualOdometry::remember_descriptor(PointId id, int feature) {
    point_descriptors_[id] = current_.features.descriptors.row(feature).clone();
}

void KeyframeVisualOdometry::make_map_keyframe() {
    if (!reference_.map_keyframe) {
        // The reference became one during a turn: it joins the map now, with the points it carried.
        reference_.map_keyframe = map_.add_keyframe(reference_.T_w_c);
        for (std::size_t i = 0; i < reference_.points.size(); ++i) {
            if (reference_.points[i] != kNoPoint) {
                map_.add_observation(reference_.points[i], *reference_.map_keyframe, reference_.bearings[i]);
            }
        }
    }
    current_.map_keyframe = map_.add_keyframe(current_.T_w_c);
    for (std::size_t c = 0; c < current_.points.size(); ++c) {
        if (current_.points[c] == kNoPoint) continue;
        map_.add_observation(current_.points[c], *current_.map_keyframe, current_.bearings[c]);
        remember_descriptor(current_.points[c], static_cast<int>(c));
    }
    // A new point of pair k, observed by the reference and the current keyframe and by `earlier` when given.
    const auto add_point = [this](const Eigen::Vector3d& p_w, const Sighting* earlier, int k) {
        const PointId id = map_.add_point(p_w);
        if (earlier != nullptr) map_.add_observation(id, earlier->keyframe, earlier->bearing);
        map_.add_observation(id, *reference_.map_keyframe, pairs_.reference_bearings[k]);
        map_.add_observation(id, *current_.map_keyframe, pairs_.current_bearings[k]);
        current_.points[pairs_.current_index[k]] = id;
        remember_descriptor(id, pairs_.current_index[k]);
    };
    const double max_error_rad = config_.motion.triangulation.max_error_px / focal_px_;
    const Pose T_ref_w = reference_.T_w_c.inverse();
    for (int k = 0; k < pairs_.size(); ++k) {
        const int c = pairs_.current_index[k];
        const int r = pairs_.reference_index[k];
        // Pairs whose reference feature has a point are either tracked already or a PnP outlier: neither is
        // triangulated again.
        if (current_.points[c] != kNoPoint || reference_.points[r] != kNoPoint) continue;
        // A feature seen since an earlier keyframe is triangulated from there. Rejecting far points for their
        // measured angle over one keyframe's baseline keeps those whose noise made them look nearer, and nearer
        // points shrink the next poses' steps: on KITTI without the bundle adjustment the steps fell from 1.40 to
        // 0.77 of their median length over 50 frames (0.3 degrees), and faster at larger angles; over the longest
        // baseline they stay within 0.92 to 1.08 for 42 frames. The reference's own bearing must agree with the
        // point, so a chain that slid onto another feature is not used.
        const std::optional<Sighting>& earlier = reference_.first_sighting[r];
        const Keyframe* origin = earlier ? map_.keyframe(earlier->keyframe) : nullptr;
        if (origin != nullptr) {
            const TriangulatedPoint point =
                triangulate(origin->T_w_c, current_.T_w_c, earlier->bearing, pairs_.current_bearings[k],
                            config_.motion.triangulation, focal_px_);
            if (point.check == TriangulationCheck::ok &&
                angle_between(T_ref_w * point.p_w, pairs_.reference_bearings[k]) <= max_error_rad) {
                add_point(point.p_w, &*earlier, k);
                continue;
            }
        }
        const TriangulatedPoint point =
            triangulate(reference_.T_w_c, current_.T_w_c, pairs_.reference_bearings[k], pairs_.current_bearings[k],
                        config_.motion.triangulation, focal_px_);
        if (point.check != TriangulationCheck::ok) {
            current_.first_sighting[c] =
                origin != nullptr ? earlier : Sighting{*reference_.map_keyframe, pairs_.reference_bearings[k]};
            continue;
        }
        add_point(point.p_w, nullptr, k);
    }
    // The adjustment, and what follows from it, is refine_map()'s, once this frame is the reference.
    unrefined_keyframe_ = true;
}

void KeyframeVisualOdometry::collect_map_correspondences(const Pose& predicted_T_w_c) {
    pnp_points_.clear();
    pnp_bearings_.clear();
    pnp_point_ids_.clear();
    pnp_feature_.clear();
    std::unordered_set<PointId> used_points;
    std::vector<unsigned char> used_features(current_.features.keypoints.size(), 0);
    auto add = [&](PointId id, const MapPoint& point, int feature) {
        if (used_features[feature] || !current_.valid[feature] || !used_points.insert(id).second) return;
        used_features[feature] = 1;
        pnp_points_.push_back(point.p_w);
        pnp_bearings_.push_back(current_.bearings[feature]);
        pnp_point_ids_.push_back(id);
        pnp_feature_.push_back(feature);
    };
    // Every window point projected through the predicted pose, matched within a window around its projection.
    const Pose T_c_w = predicted_T_w_c.inverse();
    guided_ids_.clear();
    guided_predicted_.clear();
    std::vector<cv::Mat> rows;
    for (const auto& [id, descriptor] : point_descriptors_) {
        const MapPoint* point = map_.point(id);
        if (point == nullptr) continue;
        const auto pixel = camera_.project(T_c_w * point->p_w);
        if (!pixel || pixel->x() < 0 || pixel->y() < 0 || pixel->x() >= camera_.width() ||
            pixel->y() >= camera_.height()) {
            continue;
        }
        guided_ids_.push_back(id);
        guided_predicted_.emplace_back(static_cast<float>(pixel->x()), static_cast<float>(pixel->y()));
        rows.push_back(descriptor);
    }
    if (!rows.empty()) {
        cv::vconcat(rows, guided_descriptors_);
        if (guided_.match(guided_descriptors_, guided_predicted_, current_.features, guided_matches_)) {
            for (const cv::DMatch& m : guided_matches_) {
                add(guided_ids_[m.queryIdx], *map_.point(guided_ids_[m.queryIdx]), m.trainIdx);
            }
        }
    }
    // And the reference's points among the descriptor matches, which hold when the prediction is off.
    for (int k = 0; k < pairs_.size(); ++k) {
        const PointId id = reference_.points[pairs_.reference_index[k]];
        if (id == kNoPoint) continue;
        if (const MapPoint* point = map_.point(id)) add(id, *point, pairs_.current_index[k]);
    }
}

void KeyframeVisualOdometry::track() {
    odometry_.matches = pairs_.size();
    rotation_.estimate(pairs_.reference_bearings, pairs_.current_bearings, rotation_estimate_);
    const bool no_baseline = rotation_.is_rotation_only(rotation_estimate_);

    // Constant velocity from the last good pose, over the frames since (more than one after lost frames).
    const Pose predicted_T_w_c = motion_.predicted(current_.sequence);
    collect_map_correspondences(predicted_T_w_c);
    const Pose prior = predicted_T_w_c.inverse();
    bool tracked = false;
    if (static_cast<int>(pnp_points_.size()) >= config_.motion.pnp.min_correspondences &&
        pnp_.estimate(pnp_points_, pnp_bearings_, &prior, pnp_result_)) {
        for (std::size_t j = 0; j < pnp_feature_.size(); ++j) {
            if (pnp_result_.inlier_mask[j]) current_.points[pnp_feature_[j]] = pnp_point_ids_[j];
        }
        odometry_.inliers = pnp_result_.inliers;
        accept_pose(pnp_result_.T_c_w.inverse());
        tracked = true;
    } else if (no_baseline) {
        // An in-place turn (or no motion): the rotation from the reference, its position kept.
        const Pose T_cur_ref(rotation_estimate_.R_cur_ref, Eigen::Vector3d::Zero());
        std::vector<unsigned char> keep_point(rotation_estimate_.inlier_mask.begin(),
                                              rotation_estimate_.inlier_mask.end());
        carry_reference_forward(keep_point);
        odometry_.inliers = rotation_estimate_.inliers;
        odometry_.rotation_only = true;
        accept_pose(reference_.T_w_c * T_cur_ref.inverse());
        tracked = true;
    } else {
        error_ = "tracking: " + std::to_string(pnp_points_.size()) + " map points matched, PnP found no pose with " +
                 std::to_string(config_.motion.pnp.min_inliers) + " inliers";
        odometry_.state = TrackingState::lost;
        odometry_.T_w_c = motion_.last_good_T_w_c();
    }

    KeyframeEvidence evidence;
    evidence.matches = pairs_.size();
    evidence.inlier_matches = odometry_.inliers;
    evidence.median_distance_px = median_pixel_distance(tracked);
    evidence.motion_valid = tracked;
    if (tracked) {
        evidence.rotation_deg = rad_to_deg(motion_.velocity().rotation_angle());
        evidence.translation = motion_.velocity().translation().norm();
    }
    KeyframeDecision decision = policy_.decide(evidence);
    if (tracked && !decision.new_keyframe && !decision.reset && !odometry_.rotation_only &&
        odometry_.inliers < config_.keyframe.below_inliers) {
        decision.new_keyframe = true;
        decision.rule = KeyframeRule::match_ratio;
    }
    odometry_.keyframe_rule = decision.rule;
    if (decision.reset) {
        firewall_reset();
        odometry_.state = TrackingState::lost;
        return;
    }
    if (!tracked || !decision.new_keyframe) return;
    odometry_.keyframe = true;
    // Without baseline nothing is triangulated: the frame only takes over the reference and its points.
    if (!no_baseline && !odometry_.rotation_only) make_map_keyframe();
    std::swap(reference_, current_);
    if (!unrefined_keyframe_ || defer_map_refinement_) return;
    if (auto refined = refine_map(); !refined) error_ = refined.message();
    odometry_.T_w_c = reference_.T_w_c;
}

const Odometry& KeyframeVisualOdometry::process(const Frame& frame) {
    const std::int64_t start = clock_();
    std::int64_t mark = start;
    odometry_ = Odometry{};
    odometry_.capture_time = frame.capture_time;
    odometry_.sequence = frame.sequence;
    odometry_.reset_counter = resets_;
    odometry_.T_w_c = motion_.last_good_T_w_c();
    odometry_.state = map_ready_ ? TrackingState::lost : TrackingState::initialising;
    error_.clear();
    // The last keyframe's adjustment, when the caller did not run it after that frame.
    if (auto refined = refine_map(); !refined) error_ = refined.message();
    const double refine_ms = elapsed_ms(mark);

    const Status preprocessed = preprocessor_.process(frame.image, image_);
    odometry_.times.preprocess_ms = elapsed_ms(mark);
    if (!preprocessed) {
        error_ = "preprocessing frame " + std::to_string(frame.sequence) + ": " + preprocessed.message();
        odometry_.times.total_ms = elapsed_ms(mark = start);
        return odometry_;
    }
    const Status detected = front_end_->detect(image_, cv::Mat(), current_.features);
    current_.sequence = frame.sequence;
    current_.map_keyframe.reset();
    compute_bearings(current_);
    odometry_.features = static_cast<int>(current_.features.keypoints.size());
    odometry_.times.features_ms = elapsed_ms(mark);
    if (!detected) {
        error_ = "features of frame " + std::to_string(frame.sequence) + ": " + detected.message();
        odometry_.times.total_ms = elapsed_ms(mark = start);
        return odometry_;
    }

    if (!has_reference_) {
        start_over_from(current_);
        reference_.sequence = frame.sequence;
        if (first_frame_) {
            // The world is the first camera's frame: its pose is the identity by definition.
            first_frame_ = false;
            odometry_.has_pose = true;
            motion_.start_at(frame.sequence);
        }
        odometry_.times.total_ms = elapsed_ms(mark = start);
        return odometry_;
    }

    const Status matched = matcher_.match(reference_.features, current_.features, matches_);
    collect_pairs();
    odometry_.times.matching_ms = elapsed_ms(mark);
    if (!matched) {
        error_ = "matching frame " + std::to_string(frame.sequence) + ": " + matched.message();
        odometry_.times.total_ms = elapsed_ms(mark = start);
        return odometry_;
    }

    if (map_ready_) {
        track();
    } else {
        try_initialise();
    }
    complete_frame_result(odometry_, resets_, map_, config_.motion.pnp.min_inliers);
    odometry_.times.motion_ms = refine_ms + elapsed_ms(mark);
    odometry_.times.total_ms = elapsed_ms(mark = start);
    return odometry_;
}

}  // namespace

std::unique_ptr<Pipeline> make_keyframe_matching_odometry(const PipelineConfig& config, Preprocessor preprocessor,
        std::unique_ptr<FeatureFrontEnd> front_end, DescriptorMatcher matcher, StageClock clock) {
    return std::make_unique<KeyframeVisualOdometry>(config, std::move(preprocessor), std::move(front_end),
                                   std::move(matcher), std::move(clock));
}

}  // namespace kuupvo::vo
