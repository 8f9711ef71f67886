#include "vo/odometry/visual_odometry.hpp"

#include <algorithm>
#include <cmath>

#include "vo/map/local_bundle_adjustment.hpp"
#include "vo/motion/bearing_geometry.hpp"

namespace kuupvo::vo {

namespace {
std::unique_ptr<Association> make_association(const PipelineConfig& config, OdometryContext context) {
    if (config.tracking.mode == TrackingMode::feature_tracks) return make_feature_track_association(context);
    return make_keyframe_matching_association(context);
}
}  // namespace

VisualOdometry::VisualOdometry(const PipelineConfig& config, Preprocessor preprocessor,
                               std::unique_ptr<FeatureFrontEnd> front_end, DescriptorMatcher matcher, Clock& clock)
    : config_(config),
      clock_(clock),
      preprocessor_(std::move(preprocessor)),
      camera_(preprocessor_.output_camera()),
      focal_px_(camera_.calibration().fx),
      front_end_(std::move(front_end)),
      matcher_(std::move(matcher)),
      initializer_(config_.motion, focal_px_),
      pnp_(config_.motion.pnp, focal_px_),
      rotation_(config_.motion.rotation, focal_px_),
      map_(config_.ba.window_keyframes),
      association_(make_association(config_, OdometryContext{config_, camera_, focal_px_, *front_end_, matcher_,
                                                             rotation_, map_, motion_})),
      rules_(association_->rules()),
      policy_(config_.keyframe, rules_.keyframe_below_peak_share),
      max_features_(config_.features.max_features) {
    if (config_.scale.enabled) scale_.emplace(config_.scale);
}

double VisualOdometry::elapsed_ms(std::int64_t& since) const {
    const std::int64_t now = clock_.now().ns;
    const double ms = static_cast<double>(now - since) * 1e-6;
    since = now;
    return ms;
}

void VisualOdometry::set_load_level(int level, int max_level) {
    const double share = feature_share_at_load_level(level, max_level);
    max_features_ = std::max(1, static_cast<int>(std::lround(config_.features.max_features * share)));
    front_end_->set_max_features(max_features_);
}

bool VisualOdometry::add_wheel(const WheelOdometrySample& sample) { return scale_ && scale_->add_wheel(sample); }

void VisualOdometry::accept_pose(const Pose& T_w_c) {
    motion_.accept(T_w_c, sequence_, !odometry_.rotation_only || rules_.rotation_only_sets_speed);
    association_->pose_accepted(T_w_c);
    odometry_.T_w_c = T_w_c;
    odometry_.has_pose = true;
    odometry_.state = TrackingState::tracking;
}

void VisualOdometry::firewall_reset() {
    map_.clear();
    unadjusted_keyframe_.reset();
    map_ready_ = false;
    policy_.reset();
    motion_.stop();
    ++resets_;
    association_->reset();
    // The next frame becomes the reference of a new initialisation from the last good pose.
    init_reference_.reset();
}

void VisualOdometry::start_initialisation() {
    init_reference_ = InitialisationReference{motion_.last_good_T_w_c(), sequence_};
    association_->start_reference();
}

void VisualOdometry::try_initialise() {
    const BearingPairs pairs = association_->initialisation_pairs();
    odometry_.matches = static_cast<int>(pairs.reference.size());
    const int min_matches = config_.motion.init.min_matches;
    if (odometry_.matches < min_matches) {
        // The view has changed too much since the reference: initialise from this frame instead, turned as far as
        // the pairs that are left still show.
        error_ = "initialising: " + std::to_string(odometry_.matches) +
                 " correspondences to the reference, fewer than " + std::to_string(min_matches) +
                 "; this frame becomes the reference";
        estimate_orientation(pairs);
        start_initialisation();
        return;
    }
    const TwoViewOutcome outcome = initializer_.initialise(pairs.reference, pairs.current, two_view_);
    if (outcome != TwoViewOutcome::initialised) {
        error_ = "initialising: " + std::string(outcome_name(outcome));
        // Once fewer than twice the pairs an initialisation needs are left, this oriented frame takes the
        // reference's place: a long turn in place keeps enough pairs for its orientation and for the
        // initialisation after it. Until then the reference stays, so a slow translation gathers its parallax.
        if (estimate_orientation(pairs) && odometry_.matches < 2 * min_matches) start_initialisation();
        return;
    }
    // The two-view baseline has unit length; after a reset the recent speed keeps the scale of the trajectory.
    const Pose& T_w_ref = init_reference_->T_w_c;
    const double frames = static_cast<double>(std::max<std::uint64_t>(1, sequence_ - init_reference_->sequence));
    const double scale = motion_.baseline_over(frames);
    const Pose T_cur_ref(two_view_.T_cur_ref.rotation(), two_view_.T_cur_ref.translation() * scale);
    const Pose T_w_cur = T_w_ref * T_cur_ref.inverse();
    // The motion model steps from the reference, as the two views do.
    motion_.hold(T_w_ref, init_reference_->sequence);

    const KeyframeId reference = map_.add_keyframe(T_w_ref);
    const KeyframeId current = map_.add_keyframe(T_w_cur);
    for (std::size_t k = 0; k < pairs.reference.size(); ++k) {
        if (!two_view_.point_valid[k]) {
            association_->initial_pair(k, reference, std::nullopt);
            continue;
        }
        const PointId id = map_.add_point(T_w_ref * (two_view_.points_ref[k] * scale));
        map_.add_observation(id, reference, pairs.reference[k]);
        map_.add_observation(id, current, pairs.current[k]);
        association_->initial_pair(k, reference, id);
    }
    map_ready_ = true;
    init_reference_.reset();
    odometry_.inliers = two_view_.triangulated;
    odometry_.keyframe = true;
    odometry_.keyframe_rule = KeyframeRule::initialisation;
    // The initialisation's adjustment runs at once: the first pose is worth waiting for, and it happens once.
    const Result<bool> adjusted = adjust_window();
    association_->initialised(reference, current, adjusted.ok() && *adjusted);
    accept_pose(map_.keyframe(current)->T_w_c);
    policy_.reset();
    association_->initialisation_done();
    error_.clear();
}

bool VisualOdometry::estimate_orientation(const BearingPairs& pairs) {
    rotation_.estimate(pairs.reference, pairs.current, init_rotation_);
    // A view that translates has no orientation-only pose: its position would be wrong by the translation.
    if (!rotation_.is_rotation_only(init_rotation_) || init_rotation_.inliers < config_.motion.pnp.min_inliers)
        return false;
    const Pose& T_w_ref = init_reference_->T_w_c;
    const Pose T_cur_ref(init_rotation_.R_cur_ref, Eigen::Vector3d::Zero());
    const Pose T_w_cur = T_w_ref * T_cur_ref.inverse();
    motion_.hold(T_w_cur, sequence_);
    association_->pose_accepted(T_w_cur);
    odometry_.T_w_c = T_w_cur;
    odometry_.has_pose = true;
    odometry_.rotation_only = true;
    odometry_.inliers = init_rotation_.inliers;
    odometry_.state = TrackingState::orientation_only;
    return true;
}

bool VisualOdometry::estimate_pose(const Pose& predicted_T_w_c) {
    const MapCorrespondences correspondences = association_->map_correspondences(predicted_T_w_c);
    odometry_.matches = correspondences.matches;
    const Pose prior = predicted_T_w_c.inverse();
    if (static_cast<int>(correspondences.points_w.size()) >= config_.motion.pnp.min_correspondences &&
        pnp_.estimate(correspondences.points_w, correspondences.bearings, &prior, pnp_result_)) {
        association_->pose_inliers(pnp_result_.inlier_mask);
        odometry_.inliers = pnp_result_.inliers;
        accept_pose(pnp_result_.T_c_w.inverse());
        return true;
    }
    if (const std::optional<RotationOnlyPose> turned = association_->rotation_only_pose()) {
        odometry_.inliers = turned->inliers;
        odometry_.rotation_only = true;
        accept_pose(turned->T_w_c);
        return true;
    }
    error_ = "tracking: " + std::to_string(correspondences.points_w.size()) +
             " map points matched, PnP found no "
             "pose with " +
             std::to_string(config_.motion.pnp.min_inliers) +
             " inliers and the motion is not a pure "
             "rotation";
    odometry_.state = TrackingState::lost;
    odometry_.T_w_c = motion_.last_good_T_w_c();
    return false;
}

void VisualOdometry::track(const Pose& predicted_T_w_c) {
    const bool tracked = estimate_pose(predicted_T_w_c);
    // No point is triangulated from a pose without a measured translation.
    if (tracked && !odometry_.rotation_only) association_->pose_measured();
    decide_keyframe(tracked);
}

void VisualOdometry::decide_keyframe(bool tracked) {
    const AssociationEvidence seen = association_->keyframe_evidence(tracked, odometry_.T_w_c);
    KeyframeEvidence evidence;
    evidence.matches = seen.matches;
    evidence.inlier_matches = odometry_.inliers;
    evidence.median_distance_px = seen.median_distance_px;
    evidence.motion_valid = tracked;
    evidence.translated = tracked && !odometry_.rotation_only;
    if (tracked) {
        evidence.rotation_deg = rad_to_deg(motion_.velocity().rotation_angle());
        evidence.translation = motion_.velocity().translation().norm();
    }
    const KeyframeDecision decision = policy_.decide(evidence);
    odometry_.keyframe_rule = decision.rule;
    if (decision.reset) {
        firewall_reset();
        odometry_.state = TrackingState::lost;
        return;
    }
    if (!tracked || !decision.new_keyframe) return;
    const KeyframeOutcome outcome = association_->make_keyframe(odometry_.rotation_only);
    if (!outcome.keyframe) return;
    odometry_.keyframe = true;
    policy_.keyframe_made();
    if (!outcome.map_keyframe) return;
    unadjusted_keyframe_ = outcome.map_keyframe;
    if (defer_map_refinement_) return;
    const KeyframeId keyframe = *outcome.map_keyframe;
    if (auto refined = refine(); !refined) error_ = refined.message();
    odometry_.T_w_c = map_.keyframe(keyframe)->T_w_c;
}

Result<bool> VisualOdometry::adjust_window() {
    if (!config_.ba.enabled) return false;
    auto report = adjust_local_window(map_, config_.ba, focal_px_);
    if (!report) return make_error("local bundle adjustment: " + report.message());
    return true;
}

Result<bool> VisualOdometry::refine_map() {
    std::int64_t mark = clock_.now().ns;
    Result<bool> refined = refine();
    const double ms = elapsed_ms(mark);
    odometry_.times[Stage::motion] += ms;
    odometry_.times[Stage::total] += ms;
    return refined;
}

Result<bool> VisualOdometry::refine() {
    if (!unadjusted_keyframe_) return false;
    const KeyframeId keyframe = *unadjusted_keyframe_;
    unadjusted_keyframe_.reset();
    const Result<bool> adjusted = adjust_window();
    if (adjusted.ok() && *adjusted) {
        const Pose& T_w_c = map_.keyframe(keyframe)->T_w_c;
        association_->keyframe_adjusted(T_w_c);
        motion_.correct(T_w_c);
    }
    association_->forget_lost_points();
    return adjusted;
}

void VisualOdometry::estimate(const Frame& frame) {
    const std::int64_t start = clock_.now().ns;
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
    if (auto refined = refine(); !refined) error_ = refined.message();
    const double refine_ms = elapsed_ms(mark);

    const Status preprocessed = preprocessor_.process(frame.image, image_);
    odometry_.times[Stage::preprocess] = elapsed_ms(mark);
    if (!preprocessed) {
        error_ = "preprocessing frame " + std::to_string(frame.sequence) + ": " + preprocessed.message();
        return;
    }
    const Pose predicted_T_w_c = motion_.predicted(sequence_);
    const Status found = association_->find_features(image_, sequence_, predicted_T_w_c, max_features_);
    odometry_.features = association_->features();
    odometry_.times[Stage::features] = elapsed_ms(mark);
    if (!found) {
        error_ = "features of frame " + std::to_string(frame.sequence) + ": " + found.message();
        return;
    }
    const Status associated = association_->associate();
    odometry_.features = association_->features();  // feature tracks count the tracks their matching continued
    odometry_.times[Stage::matching] = elapsed_ms(mark);
    if (!associated) {
        error_ = "matching frame " + std::to_string(frame.sequence) + ": " + associated.message();
        return;
    }

    if (first_frame_) {
        // The world is the first camera's frame: its pose is the identity by definition.
        first_frame_ = false;
        odometry_.has_pose = true;
        motion_.start_at(frame.sequence);
    }
    if (map_ready_) {
        track(predicted_T_w_c);
    } else if (!init_reference_) {
        start_initialisation();
    } else {
        try_initialise();
    }
    complete_frame_result(odometry_, resets_, map_, config_.motion.pnp.min_inliers);
    odometry_.view.image = image_;
    association_->frame_points(odometry_.view.points);
    association_->frame_done(odometry_.has_pose);
    odometry_.times[Stage::motion] = refine_ms + elapsed_ms(mark);
}

const Odometry& VisualOdometry::process(const Frame& frame) {
    const std::int64_t start = clock_.now().ns;
    estimate(frame);
    if (scale_) {
        std::int64_t mark = clock_.now().ns;
        odometry_.metric = scale_->update(odometry_);
        odometry_.times[Stage::motion] += elapsed_ms(mark);
    }
    std::int64_t mark = start;
    odometry_.times[Stage::total] = elapsed_ms(mark);
    return odometry_;
}

}  // namespace kuupvo::vo
