// vo.tracking.mode "feature_tracks": feature tracks (vo/tracking/feature_tracks.hpp) against the local map.
//   - Before a map exists, the tracks alive since the initialisation's reference frame are the pairs.
//   - With a map, the tracks that carry map points give PnP correspondences, predicted by constant velocity; when
//     PnP fails and the tracks show no baseline to the newest keyframe (an in-place turn without map points in
//     view), the rotation alone is estimated and the position is kept.
//   - A track without a point is triangulated as soon as its rays from the keyframe that first saw it and from the
//     current pose meet at a wide enough angle, so a slow drive gathers the baseline over many frames and a turn
//     never triangulates without one.
//   - A keyframe joins the map's sliding window with its tracks' observations; a turn makes none.
#include <limits>
#include <optional>

#include "vo/motion/bearing_geometry.hpp"
#include "vo/odometry/association.hpp"
#include "vo/tracking/feature_tracks.hpp"

namespace kuupvo::vo {

namespace {

class FeatureTrackAssociation final : public Association {
public:
    explicit FeatureTrackAssociation(OdometryContext context)
        : c_(context),
          tracks_(context.front_end, context.matcher, context.config.matching, context.camera,
                  context.config.features.grid, context.config.features.klt.min_distance_px) {}

    AssociationRules rules() const override {
        AssociationRules rules;
        rules.keyframe_below_peak_share = true;
        return rules;
    }
    Status find_features(const cv::Mat& image, std::uint64_t sequence, const Pose& predicted_T_w_c,
                         int max_features) override;
    Status associate() override;
    int features() const override { return tracks_.features(); }

    void start_reference() override;
    BearingPairs initialisation_pairs() override;
    void initial_pair(std::size_t k, KeyframeId reference, std::optional<PointId> point) override;
    void initialised(KeyframeId reference, KeyframeId current, bool adjusted) override;
    void initialisation_done() override {}

    MapCorrespondences map_correspondences(const Pose& predicted_T_w_c) override;
    void pose_inliers(const std::vector<unsigned char>& inlier_mask) override;
    std::optional<RotationOnlyPose> rotation_only_pose() override;
    void pose_accepted(const Pose& T_w_c) override { T_w_c_ = T_w_c; }
    void pose_measured() override;

    AssociationEvidence keyframe_evidence(bool tracked, const Pose& T_w_c) const override;
    KeyframeOutcome make_keyframe(bool rotation_only) override;
    void keyframe_adjusted(const Pose& T_w_c) override { T_w_c_ = T_w_c; }
    void forget_lost_points() override;
    void frame_points(std::vector<FramePoint>& points) override { points.swap(points_); }
    void frame_done(bool has_pose) override { last_posed_ = has_pose; }
    void reset() override;

private:
    /// One predicted pixel per track (NaN where none) for the frame in work.
    void predict_pixels(const Pose& predicted_T_w_c);

    OdometryContext c_;
    FeatureTracks tracks_;
    bool initialising_ = true;  // no map yet: the tracks' init bearings are the reference's
    Pose T_w_c_;                // of the frame in work, once estimated
    // For the prediction from the tracks' last flows: whether the last frame, and the one before it, had a pose,
    // and the pose of the one before as the motion model held it when the last frame began.
    bool last_posed_ = false, before_last_posed_ = false;
    Pose before_last_T_w_c_;
    std::vector<cv::Point2f> predicted_;
    std::vector<Eigen::Vector3d> bearings_a_, bearings_b_, pnp_points_;
    std::vector<int> pair_track_;  // track index of each pair / PnP correspondence
    RotationEstimate rotation_estimate_;
    std::vector<FramePoint> points_;  // one per track as associated, PnP's verdict added
};

Status FeatureTrackAssociation::associate() {
    const Status associated = tracks_.associate(predicted_);
    points_.clear();
    for (const Track& t : tracks_.tracks()) {
        const PointStatus status = t.age == 0                         ? PointStatus::fresh
                                   : c_.map.point(t.point) != nullptr ? PointStatus::mapped
                                                                      : PointStatus::tracked;
        points_.push_back({t.pixel.x, t.pixel.y, t.flow.x, t.flow.y, status});
    }
    return associated;
}

Status FeatureTrackAssociation::find_features(const cv::Mat& image, std::uint64_t, const Pose& predicted_T_w_c,
                                              int max_features) {
    predict_pixels(predicted_T_w_c);
    return tracks_.find(image, max_features, predicted_);
}

void FeatureTrackAssociation::predict_pixels(const Pose& predicted_T_w_c) {
    // A track with a map point is predicted at the point's projection through the predicted pose. One without,
    // when the last two frames were posed, at its inverse depth from its last flow, moved by the predicted step:
    // forward motion makes near points speed up across the image, which the flow alone misses. Otherwise it has
    // no prediction (feature tracks then flow it on as it moved the frame before).
    // The last flows were measured between the two frames before this one. Their poses are the motion model's
    // after any bundle adjustment, read here, once the adjustment has run: the same whoever ran it.
    const bool map_ready = !initialising_;
    const Pose& last_T_w_c = c_.motion.last_good_T_w_c();
    const bool flow_depth = map_ready && last_posed_ && before_last_posed_;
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
        if (const MapPoint* point = map_ready ? c_.map.point(t.point) : nullptr) {
            pixel = c_.camera.project(T_c_w * point->p_w);
        } else if (flow_depth && t.age > 0) {
            if (const auto before = c_.camera.unproject(Eigen::Vector2d(t.pixel.x - t.flow.x, t.pixel.y - t.flow.y))) {
                const double inverse_depth = inverse_depth_along(T_prev_last, *before, t.bearing);
                pixel = c_.camera.project(R_next_last * t.bearing + inverse_depth * T_next_last.translation());
            }
        }
        if (pixel) predicted_.back() = cv::Point2f(static_cast<float>(pixel->x()), static_cast<float>(pixel->y()));
    }
}

void FeatureTrackAssociation::start_reference() {
    for (Track& t : tracks_.tracks()) {
        t.seen_at_init_reference = true;
        t.init_bearing = t.bearing;
    }
}

BearingPairs FeatureTrackAssociation::initialisation_pairs() {
    bearings_a_.clear();
    bearings_b_.clear();
    pair_track_.clear();
    const auto& tracks = tracks_.tracks();
    for (std::size_t i = 0; i < tracks.size(); ++i) {
        if (!tracks[i].seen_at_init_reference) continue;
        bearings_a_.push_back(tracks[i].init_bearing);
        bearings_b_.push_back(tracks[i].bearing);
        pair_track_.push_back(static_cast<int>(i));
    }
    return {bearings_a_, bearings_b_};
}

void FeatureTrackAssociation::initial_pair(std::size_t k, KeyframeId reference, std::optional<PointId> point) {
    Track& t = tracks_.tracks()[static_cast<std::size_t>(pair_track_[k])];
    t.anchor = reference;
    t.anchor_bearing = t.init_bearing;
    if (point) t.point = *point;
}

void FeatureTrackAssociation::initialised(KeyframeId, KeyframeId current, bool adjusted) {
    for (Track& t : tracks_.tracks()) {
        t.seen_at_init_reference = false;
        t.keyframe_pixel = t.pixel;
        t.keyframe_bearing = t.bearing;
        if (!t.anchor) {
            t.anchor = current;
            t.anchor_bearing = t.bearing;
        }
    }
    initialising_ = false;
    if (!adjusted) return;
    // The motion model starts from the adjusted keyframe.
    T_w_c_ = c_.map.keyframe(current)->T_w_c;
    c_.motion.correct(T_w_c_);
    forget_lost_points();
}

MapCorrespondences FeatureTrackAssociation::map_correspondences(const Pose&) {
    pnp_points_.clear();
    bearings_b_.clear();
    pair_track_.clear();
    const auto& tracks = tracks_.tracks();
    for (std::size_t i = 0; i < tracks.size(); ++i) {
        const MapPoint* point = c_.map.point(tracks[i].point);
        if (point == nullptr) continue;
        pnp_points_.push_back(point->p_w);
        bearings_b_.push_back(tracks[i].bearing);
        pair_track_.push_back(static_cast<int>(i));
    }
    return {pnp_points_, bearings_b_, static_cast<int>(pair_track_.size())};
}

void FeatureTrackAssociation::pose_inliers(const std::vector<unsigned char>& inlier_mask) {
    // An outlier is a track that slid off its feature or a point triangulated wrongly: the track ends, the point
    // stays for the bundle adjustment to judge.
    std::vector<unsigned char> drop(tracks_.tracks().size(), 0);
    for (std::size_t j = 0; j < pair_track_.size(); ++j) {
        const auto track = static_cast<std::size_t>(pair_track_[j]);
        if (!inlier_mask[j]) drop[track] = 1;
        points_[track].status = inlier_mask[j] ? PointStatus::inlier : PointStatus::outlier;
    }
    tracks_.remove(drop);
}

std::optional<RotationOnlyPose> FeatureTrackAssociation::rotation_only_pose() {
    // Against the newest keyframe, not the previous frame: between two frames of a slow drive every motion looks
    // like a rotation.
    const Keyframe* keyframe = c_.map.keyframes().empty() ? nullptr : &c_.map.keyframes().back();
    if (keyframe == nullptr) return std::nullopt;
    bearings_a_.clear();
    bearings_b_.clear();
    for (const Track& t : tracks_.tracks()) {
        if (!t.keyframe_pixel) continue;
        bearings_a_.push_back(t.keyframe_bearing);
        bearings_b_.push_back(t.bearing);
    }
    c_.rotation.estimate(bearings_a_, bearings_b_, rotation_estimate_);
    if (!c_.rotation.is_rotation_only(rotation_estimate_)) return std::nullopt;
    // An in-place turn (or no motion): the rotation from the keyframe, its position kept.
    const Pose T_cur_kf(rotation_estimate_.R_cur_ref, Eigen::Vector3d::Zero());
    return RotationOnlyPose{keyframe->T_w_c * T_cur_kf.inverse(), rotation_estimate_.inliers};
}

void FeatureTrackAssociation::pose_measured() {
    // Every track without a point whose rays from its anchor keyframe and from here meet at a wide enough angle.
    for (Track& t : tracks_.tracks()) {
        if (t.point != kNoPoint && c_.map.point(t.point) != nullptr) continue;
        t.point = kNoPoint;
        if (!t.anchor) continue;
        const Keyframe* anchor = c_.map.keyframe(*t.anchor);
        if (anchor == nullptr) {
            t.anchor.reset();
            continue;
        }
        const TriangulatedPoint point = triangulate(anchor->T_w_c, T_w_c_, t.anchor_bearing, t.bearing,
                                                    c_.config.motion.triangulation, c_.focal_px);
        if (point.check != TriangulationCheck::ok) continue;
        t.point = c_.map.add_point(point.p_w);
        c_.map.add_observation(t.point, *t.anchor, t.anchor_bearing);
    }
}

void FeatureTrackAssociation::forget_lost_points() {
    // Points removed by the adjustment or gone with the oldest keyframe, and anchors that left the window.
    for (Track& t : tracks_.tracks()) {
        if (t.point != kNoPoint && c_.map.point(t.point) == nullptr) t.point = kNoPoint;
        if (t.anchor && c_.map.keyframe(*t.anchor) == nullptr) t.anchor.reset();
    }
}

AssociationEvidence FeatureTrackAssociation::keyframe_evidence(bool tracked, const Pose& T_w_c) const {
    // The median distance of the tracks to their keyframe pixels [px], without the rotation since the keyframe
    // when the frame was tracked and vo.keyframe.median_distance_without_rotation is set.
    std::vector<double> distances;
    const Map& map = c_.map;
    if (tracked && c_.config.keyframe.median_distance_without_rotation && !map.keyframes().empty()) {
        const Eigen::Matrix3d R_cur_kf =
            T_w_c.rotation_matrix().transpose() * map.keyframes().back().T_w_c.rotation_matrix();
        for (const Track& t : tracks_.tracks())
            if (t.keyframe_pixel)
                distances.push_back(derotated_distance_px(R_cur_kf, t.keyframe_bearing, t.bearing, c_.focal_px));
    } else {
        for (const Track& t : tracks_.tracks()) {
            if (!t.keyframe_pixel) continue;
            const cv::Point2f d = t.pixel - *t.keyframe_pixel;
            distances.push_back(std::hypot(d.x, d.y));
        }
    }
    // A frame that could not be tracked counts as a failed one, so that repeated failure ends in a firewall reset.
    return {tracked ? tracks_.continued() : 0, median_in_place(distances)};
}

KeyframeOutcome FeatureTrackAssociation::make_keyframe(bool rotation_only) {
    // A keyframe needs a pose with a measured translation: during a turn the tracks wait for the next one.
    if (rotation_only) return {};
    const KeyframeId id = c_.map.add_keyframe(T_w_c_);
    forget_lost_points();
    for (Track& t : tracks_.tracks()) {
        t.keyframe_pixel = t.pixel;
        t.keyframe_bearing = t.bearing;
        if (t.point != kNoPoint) {
            c_.map.add_observation(t.point, id, t.bearing);
        } else if (!t.anchor) {
            t.anchor = id;
            t.anchor_bearing = t.bearing;
        }
    }
    return {true, id};
}

void FeatureTrackAssociation::reset() {
    initialising_ = true;
    for (Track& t : tracks_.tracks()) {
        t.point = kNoPoint;
        t.anchor.reset();
        t.keyframe_pixel.reset();
        t.seen_at_init_reference = false;
    }
}

}  // namespace

std::unique_ptr<Association> make_feature_track_association(OdometryContext context) {
    return std::make_unique<FeatureTrackAssociation>(context);
}

}  // namespace kuupvo::vo
