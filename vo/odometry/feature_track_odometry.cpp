// vo.tracking.mode "feature_tracks": monocular VO on feature tracks (vo/tracking/feature_tracks.hpp) against a
// local map.
//   - Before a map exists, the tracks alive since the initialisation's reference frame go to the two-view
//     initialiser (E or H, with the parallax checks); too few of them left, and this frame becomes the reference.
//   - With a map, the tracks that carry map points give PnP correspondences, predicted by constant velocity; when
//     PnP fails and the tracks show no baseline (an in-place turn without map points in view), the rotation alone is
//     estimated from the previous frame and the position is kept.
//   - A track without a point is triangulated as soon as its rays from the keyframe that first saw it and from the
//     current pose meet at a wide enough angle, so a slow drive gathers the baseline over many frames and a turn
//     never triangulates without one.
//   - The keyframe policy decides when the frame joins the map's sliding window: its tracks add their observations,
//     and the window is bundle-adjusted.
// A firewall reset drops the map and initialises again from the last good pose, at the recent speed as the scale.
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "vo/features/front_end_factory.hpp"
#include "vo/map/local_bundle_adjustment.hpp"
#include "vo/map/map.hpp"
#include "vo/matching/descriptor_matcher.hpp"
#include "vo/motion/bearing_geometry.hpp"
#include "vo/motion/pnp_estimator.hpp"
#include "vo/motion/rotation_estimator.hpp"
#include "vo/motion/two_view_initializer.hpp"
#include "vo/odometry/motion_history.hpp"
#include "vo/odometry/odometries.hpp"
#include "vo/preprocess/preprocessor.hpp"
#include "vo/tracking/feature_tracks.hpp"

namespace kuupvo::vo {

namespace {

class TrackingVisualOdometry final : public Pipeline {
public:
    TrackingVisualOdometry(const PipelineConfig& config, Preprocessor preprocessor,
                           std::unique_ptr<FeatureFrontEnd> front_end, DescriptorMatcher matcher, StageClock clock)
        : config_(config),
          preprocessor_(std::move(preprocessor)),
          camera_(preprocessor_.output_camera()),
          focal_px_(camera_.calibration().fx),
          front_end_(std::move(front_end)),
          matcher_(std::move(matcher)),
          tracks_(*front_end_, matcher_, config.matching, camera_, config.features.grid,
                  config.features.klt.min_distance_px),
          initializer_(config.motion, focal_px_),
          pnp_(config.motion.pnp, focal_px_),
          rotation_(config.motion.rotation, focal_px_),
          policy_(config.keyframe),
          map_(config.ba.window_keyframes),
          clock_(std::move(clock)),
          max_tracks_(config.features.max_features) {}

    const Odometry& process(const Frame& frame) override;
    void defer_map_refinement(bool deferred) override { defer_map_refinement_ = deferred; }
    Result<bool> refine_map() override;
    void reset() override { firewall_reset(); }
    void set_load_level(int level, int max_level) override {
        const double share = feature_share_at_load_level(level, max_level);
        max_tracks_ = std::max(1, static_cast<int>(std::lround(config_.features.max_features * share)));
        front_end_->set_max_features(max_tracks_);
    }
    const std::string& last_error() const override { return error_; }

private:
    double elapsed_ms(std::int64_t& since) const {
        const std::int64_t now = clock_();
        const double ms = static_cast<double>(now - since) * 1e-6;
        since = now;
        return ms;
    }
    /// One predicted pixel per track (NaN where none) for the frame in work.
    void predict_pixels(const Pose& predicted_T_w_c);
    void start_initialisation();
    void try_initialise();
    void track(const Pose& predicted_T_w_c);
    bool estimate_pose(const Pose& predicted_T_w_c);
    bool estimate_rotation_only();
    void triangulate_new_points();
    void make_keyframe();
    /// The window's bundle adjustment; `newest` is the keyframe whose adjusted pose the motion model takes.
    Status bundle_adjust(KeyframeId newest);
    void forget_lost_points();
    void firewall_reset();
    void accept_pose(const Pose& T_w_c);
    /// Median distance of the tracks to their keyframe pixels [px], without the rotation since the keyframe when
    /// the frame was tracked and vo.keyframe.median_distance_without_rotation is set.
    double median_keyframe_distance(bool tracked) const;

    PipelineConfig config_;
    Preprocessor preprocessor_;
    CameraModel camera_;
    double focal_px_;
    std::unique_ptr<FeatureFrontEnd> front_end_;
    DescriptorMatcher matcher_;
    FeatureTracks tracks_;
    TwoViewInitializer initializer_;
    PnpEstimator pnp_;
    RotationEstimator rotation_;
    KeyframePolicy policy_;
    Map map_;
    StageClock clock_;
    int max_tracks_;

    cv::Mat image_;
    bool first_frame_ = true;
    bool map_ready_ = false;
    bool init_reference_set_ = false;
    Pose init_reference_T_w_c_;          // pose of the initialisation's reference frame
    std::uint64_t init_reference_sequence_ = 0;
    std::uint64_t sequence_ = 0;        // of the frame in work
    Pose T_w_c_;                        // of the frame in work, once estimated
    // For the prediction from the tracks' last flows: whether the last frame, and the one before it, had a pose,
    // and the pose of the one before as the motion model held it when the last frame began.
    bool last_posed_ = false, before_last_posed_ = false;
    Pose before_last_T_w_c_;
    MotionHistory motion_;
    std::vector<cv::Point2f> predicted_;
    std::vector<Eigen::Vector3d> bearings_a_, bearings_b_, pnp_points_;
    std::vector<int> pair_track_;       // track index of each pair / PnP correspondence
    TwoViewResult two_view_;
    RotationEstimate rotation_estimate_;
    PnpResult pnp_result_;
    std::uint32_t resets_ = 0;
    int peak_inliers_since_keyframe_ = 0;
    bool defer_map_refinement_ = false;
    std::optional<KeyframeId> unadjusted_keyframe_;  // the keyframe whose bundle adjustment refine_map() owes
    Odometry odometry_;
    std::string error_;
};

void TrackingVisualOdometry::accept_pose(const Pose& T_w_c) {
    motion_.accept(T_w_c, sequence_, !odometry_.rotation_only);
    T_w_c_ = T_w_c;
    odometry_.T_w_c = T_w_c;
    odometry_.has_pose = true;
    odometry_.state = TrackingState::tracking;
}

void TrackingVisualOdometry::predict_pixels(const Pose& predicted_T_w_c) {
    // A track with a map point is predicted at the point's projection through the predicted pose. One without,
    // when the last two frames were posed, at its inverse depth from its last flow, moved by the predicted step:
    // forward motion makes near points speed up across the image, which the flow alone misses. Otherwise it has
    // no prediction (feature tracks then flow it on as it moved the frame before).
    // The last flows were measured between the two frames before this one. Their poses are the motion model's
    // after any bundle adjustment, read here, once the adjustment has run: the same whoever ran it.
    const Pose& last_T_w_c = motion_.last_good_T_w_c();
    const bool flow_depth = map_ready_ && last_posed_ && before_last_posed_;
    const Pose T_prev_last = before_last_T_w_c_.inverse() * last_T_w_c;
    before_last_T_w_c_ = last_T_w_c;
    before_last_posed_ = last_posed_;
    const Pose T_c_w = predicted_T_w_c.inverse();
    const Pose T_next_last = T_c_w * last_T_w_c;
    const Eigen::Matrix3d R_next_last = T_next_last.rotation_matrix();
    const cv::Point2f none(std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::quiet_NaN());
    predicted_.clear();
    for (const Track& t : tracks_.tracks()) {
        predicted_.push_back(none);
        std::optional<Eigen::Vector2d> pixel;
        if (const MapPoint* point = map_ready_ ? map_.point(t.point) : nullptr) {
            pixel = camera_.project(T_c_w * point->p_w);
        } else if (flow_depth && t.age > 0) {
            if (const auto before = camera_.unproject(Eigen::Vector2d(t.pixel.x - t.flow.x, t.pixel.y - t.flow.y))) {
                const double inverse_depth = inverse_depth_along(T_prev_last, *before, t.bearing);
                pixel = camera_.project(R_next_last * t.bearing + inverse_depth * T_next_last.translation());
            }
        }
        if (pixel) predicted_.back() = cv::Point2f(static_cast<float>(pixel->x()), static_cast<float>(pixel->y()));
    }
}

void TrackingVisualOdometry::start_initialisation() {
    init_reference_set_ = true;
    init_reference_T_w_c_ = motion_.last_good_T_w_c();
    init_reference_sequence_ = sequence_;
    for (Track& t : tracks_.tracks()) {
        t.seen_at_init_reference = true;
        t.init_bearing = t.bearing;
    }
}

void TrackingVisualOdometry::try_initialise() {
    bearings_a_.clear();
    bearings_b_.clear();
    pair_track_.clear();
    auto& tracks = tracks_.tracks();
    for (std::size_t i = 0; i < tracks.size(); ++i) {
        if (!tracks[i].seen_at_init_reference) continue;
        bearings_a_.push_back(tracks[i].init_bearing);
        bearings_b_.push_back(tracks[i].bearing);
        pair_track_.push_back(static_cast<int>(i));
    }
    odometry_.matches = static_cast<int>(pair_track_.size());
    if (odometry_.matches < config_.motion.init.min_matches) {
        // Too few tracks survive from the reference: initialise from this frame instead.
        error_ = "initialising: " + std::to_string(odometry_.matches) + " tracks from the reference, fewer than " +
                 std::to_string(config_.motion.init.min_matches) + "; this frame becomes the reference";
        start_initialisation();
        return;
    }
    const TwoViewOutcome outcome = initializer_.initialise(bearings_a_, bearings_b_, two_view_);
    if (outcome != TwoViewOutcome::initialised) {
        error_ = "initialising: " + std::string(outcome_name(outcome));
        return;
    }
    // The two-view baseline has unit length; after a reset the recent speed keeps the scale of the trajectory.
    const double frames = static_cast<double>(std::max<std::uint64_t>(1, sequence_ - init_reference_sequence_));
    const double scale = motion_.baseline_over(frames);
    const Pose T_cur_ref(two_view_.T_cur_ref.rotation(), two_view_.T_cur_ref.translation() * scale);
    const Pose T_w_cur = init_reference_T_w_c_ * T_cur_ref.inverse();

    const KeyframeId reference = map_.add_keyframe(init_reference_T_w_c_);
    const KeyframeId current = map_.add_keyframe(T_w_cur);
    for (std::size_t k = 0; k < pair_track_.size(); ++k) {
        Track& t = tracks[static_cast<std::size_t>(pair_track_[k])];
        t.anchor = reference;
        t.anchor_bearing = t.init_bearing;
        if (!two_view_.point_valid[k]) continue;
        const PointId id = map_.add_point(init_reference_T_w_c_ * (two_view_.points_ref[k] * scale));
        map_.add_observation(id, reference, bearings_a_[k]);
        map_.add_observation(id, current, bearings_b_[k]);
        t.point = id;
    }
    for (Track& t : tracks) {
        t.seen_at_init_reference = false;
        t.keyframe_pixel = t.pixel;
        t.keyframe_bearing = t.bearing;
        if (!t.anchor) {
            t.anchor = current;
            t.anchor_bearing = t.bearing;
        }
    }
    init_reference_set_ = false;
    map_ready_ = true;
    peak_inliers_since_keyframe_ = 0;
    odometry_.inliers = two_view_.triangulated;
    odometry_.keyframe = true;
    odometry_.keyframe_rule = KeyframeRule::initialisation;
    // The initialisation's adjustment runs at once: the first pose is worth waiting for, and it happens once.
    if (auto adjusted = bundle_adjust(current); !adjusted) error_ = adjusted.message();
    accept_pose(map_.keyframe(current)->T_w_c);
    policy_.reset();
    error_.clear();
}

bool TrackingVisualOdometry::estimate_pose(const Pose& predicted_T_w_c) {
    pnp_points_.clear();
    bearings_b_.clear();
    pair_track_.clear();
    auto& tracks = tracks_.tracks();
    for (std::size_t i = 0; i < tracks.size(); ++i) {
        const MapPoint* point = map_.point(tracks[i].point);
        if (point == nullptr) continue;
        pnp_points_.push_back(point->p_w);
        bearings_b_.push_back(tracks[i].bearing);
        pair_track_.push_back(static_cast<int>(i));
    }
    odometry_.matches = static_cast<int>(pair_track_.size());
    const Pose prior = predicted_T_w_c.inverse();
    if (odometry_.matches < config_.motion.pnp.min_correspondences ||
        !pnp_.estimate(pnp_points_, bearings_b_, &prior, pnp_result_)) {
        return false;
    }
    // An outlier is a track that slid off its feature or a point triangulated wrongly: the track ends, the point
    // stays for the bundle adjustment to judge.
    std::vector<unsigned char> drop(tracks.size(), 0);
    for (std::size_t j = 0; j < pair_track_.size(); ++j)
        if (!pnp_result_.inlier_mask[j]) drop[static_cast<std::size_t>(pair_track_[j])] = 1;
    tracks_.remove(drop);
    odometry_.inliers = pnp_result_.inliers;
    accept_pose(pnp_result_.T_c_w.inverse());
    return true;
}

bool TrackingVisualOdometry::estimate_rotation_only() {
    // Against the newest keyframe, not the previous frame: between two frames of a slow drive every motion looks
    // like a rotation.
    const Keyframe* keyframe = map_.keyframes().empty() ? nullptr : &map_.keyframes().back();
    if (keyframe == nullptr) return false;
    bearings_a_.clear();
    bearings_b_.clear();
    for (const Track& t : tracks_.tracks()) {
        if (!t.keyframe_pixel) continue;
        bearings_a_.push_back(t.keyframe_bearing);
        bearings_b_.push_back(t.bearing);
    }
    rotation_.estimate(bearings_a_, bearings_b_, rotation_estimate_);
    if (!rotation_.is_rotation_only(rotation_estimate_)) return false;
    // An in-place turn (or no motion): the rotation from the keyframe, its position kept.
    const Pose T_cur_kf(rotation_estimate_.R_cur_ref, Eigen::Vector3d::Zero());
    odometry_.inliers = rotation_estimate_.inliers;
    odometry_.rotation_only = true;
    accept_pose(keyframe->T_w_c * T_cur_kf.inverse());
    return true;
}

void TrackingVisualOdometry::triangulate_new_points() {
    // Every track without a point whose rays from its anchor keyframe and from here meet at a wide enough angle.
    for (Track& t : tracks_.tracks()) {
        if (t.point != kNoPoint && map_.point(t.point) != nullptr) continue;
        t.point = kNoPoint;
        if (!t.anchor) continue;
        const Keyframe* anchor = map_.keyframe(*t.anchor);
        if (anchor == nullptr) {
            t.anchor.reset();
            continue;
        }
        const TriangulatedPoint point = triangulate(anchor->T_w_c, T_w_c_, t.anchor_bearing, t.bearing,
                                                    config_.motion.triangulation, focal_px_);
        if (point.check != TriangulationCheck::ok) continue;
        t.point = map_.add_point(point.p_w);
        map_.add_observation(t.point, *t.anchor, t.anchor_bearing);
    }
}

Status TrackingVisualOdometry::bundle_adjust(KeyframeId newest) {
    if (!config_.ba.enabled) return {};
    auto report = adjust_local_window(map_, config_.ba, focal_px_);
    if (!report) return make_error("local bundle adjustment: " + report.message());
    if (const Keyframe* kf = map_.keyframe(newest)) {
        T_w_c_ = kf->T_w_c;
        motion_.correct(kf->T_w_c);
    }
    forget_lost_points();
    return {};
}

Result<bool> TrackingVisualOdometry::refine_map() {
    if (!unadjusted_keyframe_) return false;
    const KeyframeId keyframe = *unadjusted_keyframe_;
    unadjusted_keyframe_.reset();
    if (auto adjusted = bundle_adjust(keyframe); !adjusted) return adjusted.error();
    return true;
}

void TrackingVisualOdometry::forget_lost_points() {
    // Points removed by the adjustment or gone with the oldest keyframe, and anchors that left the window.
    for (Track& t : tracks_.tracks()) {
        if (t.point != kNoPoint && map_.point(t.point) == nullptr) t.point = kNoPoint;
        if (t.anchor && map_.keyframe(*t.anchor) == nullptr) t.anchor.reset();
    }
}

void TrackingVisualOdometry::make_keyframe() {
    const KeyframeId id = map_.add_keyframe(T_w_c_);
    peak_inliers_since_keyframe_ = 0;
    forget_lost_points();
    for (Track& t : tracks_.tracks()) {
        t.keyframe_pixel = t.pixel;
        t.keyframe_bearing = t.bearing;
        if (t.point != kNoPoint) {
            map_.add_observation(t.point, id, t.bearing);
        } else if (!t.anchor) {
            t.anchor = id;
            t.anchor_bearing = t.bearing;
        }
    }
    if (!config_.ba.enabled) return;
    unadjusted_keyframe_ = id;
    if (defer_map_refinement_) return;
    if (auto refined = refine_map(); !refined) error_ = refined.message();
    odometry_.T_w_c = T_w_c_;
}

double TrackingVisualOdometry::median_keyframe_distance(bool tracked) const {
    std::vector<double> distances;
    if (tracked && config_.keyframe.median_distance_without_rotation && !map_.keyframes().empty()) {
        const Eigen::Matrix3d R_cur_kf =
            T_w_c_.rotation_matrix().transpose() * map_.keyframes().back().T_w_c.rotation_matrix();
        for (const Track& t : tracks_.tracks())
            if (t.keyframe_pixel)
                distances.push_back(derotated_distance_px(R_cur_kf, t.keyframe_bearing, t.bearing, focal_px_));
        return median_in_place(distances);
    }
    for (const Track& t : tracks_.tracks()) {
        if (!t.keyframe_pixel) continue;
        const cv::Point2f d = t.pixel - *t.keyframe_pixel;
        distances.push_back(std::hypot(d.x, d.y));
    }
    return median_in_place(distances);
}

void TrackingVisualOdometry::track(const Pose& predicted_T_w_c) {
    bool tracked = estimate_pose(predicted_T_w_c);
    if (!tracked) tracked = estimate_rotation_only();
    if (!tracked) {
        error_ = "tracking: " + std::to_string(odometry_.matches) +
                 " tracks with a map point, PnP found no pose with " +
                 std::to_string(config_.motion.pnp.min_inliers) + " inliers and the motion is not a pure rotation";
        odometry_.state = TrackingState::lost;
        odometry_.T_w_c = motion_.last_good_T_w_c();
    }
    // No point is triangulated from a pose without a measured translation.
    if (tracked && !odometry_.rotation_only) triangulate_new_points();

    KeyframeEvidence evidence;
    // A frame that could not be tracked counts as a failed one, so that repeated failure ends in a firewall reset.
    evidence.matches = tracked ? tracks_.continued() : 0;
    evidence.inlier_matches = odometry_.inliers;
    evidence.median_distance_px = median_keyframe_distance(tracked);
    evidence.motion_valid = tracked;
    if (tracked) {
        evidence.rotation_deg = rad_to_deg(motion_.velocity().rotation_angle());
        evidence.translation = motion_.velocity().translation().norm();
    }
    KeyframeDecision decision = policy_.decide(evidence);
    const bool translated = tracked && !odometry_.rotation_only;
    if (translated) peak_inliers_since_keyframe_ = std::max(peak_inliers_since_keyframe_, odometry_.inliers);
    const bool map_thinned =
        odometry_.inliers < config_.keyframe.below_inliers ||
        odometry_.inliers < config_.keyframe.below_peak_share * peak_inliers_since_keyframe_;
    if (translated && !decision.new_keyframe && !decision.reset && map_thinned) {
        decision.new_keyframe = true;
        decision.rule = KeyframeRule::match_ratio;
    }
    odometry_.keyframe_rule = decision.rule;
    if (decision.reset) {
        firewall_reset();
        odometry_.state = TrackingState::lost;
        return;
    }
    // A keyframe needs a pose with a measured translation: during a turn the tracks wait for the next one.
    if (!tracked || odometry_.rotation_only || !decision.new_keyframe) return;
    odometry_.keyframe = true;
    make_keyframe();
}

void TrackingVisualOdometry::firewall_reset() {
    map_.clear();
    unadjusted_keyframe_.reset();
    map_ready_ = false;
    policy_.reset();
    peak_inliers_since_keyframe_ = 0;
    motion_.stop();
    ++resets_;
    for (Track& t : tracks_.tracks()) {
        t.point = kNoPoint;
        t.anchor.reset();
        t.keyframe_pixel.reset();
        t.seen_at_init_reference = false;
    }
    // The next frame becomes the reference of a new initialisation from the last good pose.
    init_reference_set_ = false;
}

const Odometry& TrackingVisualOdometry::process(const Frame& frame) {
    const std::int64_t start = clock_();
    std::int64_t mark = start;
    odometry_ = Odometry{};
    odometry_.capture_time = frame.capture_time;
    odometry_.sequence = frame.sequence;
    odometry_.reset_counter = resets_;
    odometry_.T_w_c = motion_.last_good_T_w_c();
    odometry_.state = map_ready_ ? TrackingState::lost : TrackingState::initialising;
    error_.clear();
    sequence_ = frame.sequence;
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
    const Pose predicted_T_w_c = motion_.predicted(sequence_);
    predict_pixels(predicted_T_w_c);
    const Status found = tracks_.find(image_, max_tracks_, predicted_);
    odometry_.times.features_ms = elapsed_ms(mark);
    const Status associated = found ? tracks_.associate(predicted_) : found;
    odometry_.features = tracks_.features();
    odometry_.times.matching_ms = elapsed_ms(mark);
    if (!associated) {
        error_ = "features of frame " + std::to_string(frame.sequence) + ": " + associated.message();
        odometry_.times.total_ms = elapsed_ms(mark = start);
        return odometry_;
    }

    if (first_frame_) {
        // The world is the first camera's frame: its pose is the identity by definition.
        first_frame_ = false;
        odometry_.has_pose = true;
        motion_.start_at(frame.sequence);
    }
    if (map_ready_) {
        track(predicted_T_w_c);
    } else if (!init_reference_set_) {
        start_initialisation();
    } else {
        try_initialise();
    }
    complete_frame_result(odometry_, resets_, map_, config_.motion.pnp.min_inliers);
    last_posed_ = odometry_.has_pose;
    odometry_.times.motion_ms = refine_ms + elapsed_ms(mark);
    odometry_.times.total_ms = elapsed_ms(mark = start);
    return odometry_;
}

}  // namespace

std::unique_ptr<Pipeline> make_feature_track_odometry(const PipelineConfig& config, Preprocessor preprocessor,
        std::unique_ptr<FeatureFrontEnd> front_end, DescriptorMatcher matcher, StageClock clock) {
    return std::make_unique<TrackingVisualOdometry>(config, std::move(preprocessor), std::move(front_end),
                                   std::move(matcher), std::move(clock));
}

}  // namespace kuupvo::vo
