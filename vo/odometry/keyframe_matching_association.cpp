// vo.tracking.mode "keyframe_matching": each frame's features are matched against the reference keyframe's.
//   - Before a map exists, the pairs go to the two-view initialiser.
//   - With a map, every window point is projected through the predicted pose and matched within a window around
//     its projection (guided matching), and the reference's points among the descriptor matches are added; when PnP
//     fails and the pairs show no baseline (an in-place turn), the rotation from the reference alone is estimated.
//   - At a keyframe with a baseline the frame joins the map, and its unmapped pairs are triangulated (from the
//     earliest keyframe each was matched in since); during a turn it only becomes the new reference, carrying its
//     map points on, so that no point is triangulated without baseline.
#include <optional>
#include <unordered_map>
#include <unordered_set>

#include "vo/matching/guided_matcher.hpp"
#include "vo/motion/bearing_geometry.hpp"
#include "vo/odometry/association.hpp"

namespace kuupvo::vo {

namespace {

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
    std::vector<PointId> points;  ///< map point per keypoint, kNoPoint when none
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

class KeyframeMatchingAssociation final : public Association {
public:
    explicit KeyframeMatchingAssociation(OdometryContext context) : c_(context), guided_(context.config.matching) {}

    AssociationRules rules() const override {
        AssociationRules rules;
        rules.rotation_only_sets_speed = true;
        return rules;
    }
    Status find_features(const cv::Mat& image, std::uint64_t sequence, const Pose&, int) override;
    Status associate() override;
    int features() const override { return static_cast<int>(current_.features.keypoints.size()); }

    void start_reference() override;
    BearingPairs initialisation_pairs() override { return {pairs_.reference_bearings, pairs_.current_bearings}; }
    void initial_pair(std::size_t k, KeyframeId reference, std::optional<PointId> point) override;
    void initialised(KeyframeId reference, KeyframeId current, bool adjusted) override;
    void initialisation_done() override { std::swap(reference_, current_); }

    MapCorrespondences map_correspondences(const Pose& predicted_T_w_c) override;
    void pose_inliers(const std::vector<unsigned char>& inlier_mask) override;
    std::optional<RotationOnlyPose> rotation_only_pose() override;
    void pose_accepted(const Pose& T_w_c) override { current_.T_w_c = T_w_c; }
    void pose_measured() override {}

    AssociationEvidence keyframe_evidence(bool tracked, const Pose& T_w_c) const override;
    KeyframeOutcome make_keyframe(bool rotation_only) override;
    void keyframe_adjusted(const Pose& T_w_c) override { reference_.T_w_c = T_w_c; }
    void forget_lost_points() override;
    void frame_points(std::vector<FramePoint>& points) override { points.swap(points_); }
    void frame_done(bool) override {}
    void reset() override;

private:
    void compute_bearings(ViewFeatures& view) const;
    void collect_pairs();
    void make_map_keyframe();
    void carry_reference_forward(const std::vector<unsigned char>& keep_point_of_pair);
    void remember_descriptor(PointId id, int feature);

    OdometryContext c_;
    GuidedMatcher guided_;
    ViewFeatures reference_, current_;
    bool has_reference_ = false;
    std::vector<cv::DMatch> matches_;
    Pairs pairs_;
    RotationEstimate rotation_estimate_;
    bool no_baseline_ = false;  // this frame's pairs show no baseline to the reference
    std::vector<Eigen::Vector3d> pnp_points_, pnp_bearings_;
    std::vector<PointId> pnp_point_ids_;
    std::vector<int> pnp_feature_;                            // current feature of each PnP correspondence
    std::unordered_map<PointId, cv::Mat> point_descriptors_;  // the newest descriptor of each map point
    std::vector<PointId> guided_ids_;
    std::vector<cv::Point2f> guided_predicted_;
    cv::Mat guided_descriptors_;
    std::vector<cv::DMatch> guided_matches_;
    std::vector<FramePoint> points_;  // one per current keypoint as matched, PnP's verdict added
};

void KeyframeMatchingAssociation::compute_bearings(ViewFeatures& view) const {
    const auto& keypoints = view.features.keypoints;
    view.bearings.resize(keypoints.size());
    view.valid.assign(keypoints.size(), 0);
    view.points.assign(keypoints.size(), kNoPoint);
    view.first_sighting.assign(keypoints.size(), std::nullopt);
    for (std::size_t i = 0; i < keypoints.size(); ++i) {
        if (auto bearing = c_.camera.unproject(Eigen::Vector2d(keypoints[i].pt.x, keypoints[i].pt.y))) {
            view.bearings[i] = *bearing;
            view.valid[i] = 1;
        }
    }
}

Status KeyframeMatchingAssociation::find_features(const cv::Mat& image, std::uint64_t sequence, const Pose&, int) {
    const Status detected = c_.front_end.detect(image, cv::Mat(), current_.features);
    current_.sequence = sequence;
    current_.map_keyframe.reset();
    compute_bearings(current_);
    return detected;
}

Status KeyframeMatchingAssociation::associate() {
    points_.clear();
    for (const cv::KeyPoint& k : current_.features.keypoints)
        points_.push_back({k.pt.x, k.pt.y, 0, 0, PointStatus::fresh});
    if (!has_reference_) return {};
    const Status matched = c_.matcher.match(reference_.features, current_.features, matches_);
    collect_pairs();
    for (int k = 0; k < pairs_.size(); ++k) {
        FramePoint& point = points_[pairs_.current_index[k]];
        const cv::Point2f& before = reference_.features.keypoints[pairs_.reference_index[k]].pt;
        point.flow_x = point.x - before.x;
        point.flow_y = point.y - before.y;
        const bool mapped = c_.map.point(reference_.points[pairs_.reference_index[k]]) != nullptr;
        point.status = mapped ? PointStatus::mapped : PointStatus::tracked;
    }
    return matched;
}

void KeyframeMatchingAssociation::collect_pairs() {
    pairs_.clear();
    for (const cv::DMatch& m : matches_) {
        if (!reference_.valid[m.queryIdx] || !current_.valid[m.trainIdx]) continue;
        pairs_.reference_index.push_back(m.queryIdx);
        pairs_.current_index.push_back(m.trainIdx);
        pairs_.reference_bearings.push_back(reference_.bearings[m.queryIdx]);
        pairs_.current_bearings.push_back(current_.bearings[m.trainIdx]);
    }
}

void KeyframeMatchingAssociation::start_reference() {
    std::swap(reference_, current_);
    reference_.T_w_c = c_.motion.last_good_T_w_c();
    reference_.map_keyframe.reset();
    std::fill(reference_.points.begin(), reference_.points.end(), kNoPoint);
    std::fill(reference_.first_sighting.begin(), reference_.first_sighting.end(), std::nullopt);
    has_reference_ = true;
}

void KeyframeMatchingAssociation::reset() {
    point_descriptors_.clear();
    has_reference_ = false;
}

void KeyframeMatchingAssociation::initial_pair(std::size_t k, KeyframeId reference, std::optional<PointId> point) {
    const int r = pairs_.reference_index[k];
    const int c = pairs_.current_index[k];
    if (!point) {
        current_.first_sighting[c] = Sighting{reference, pairs_.reference_bearings[k]};
        return;
    }
    reference_.points[r] = *point;
    current_.points[c] = *point;
    remember_descriptor(*point, c);
}

void KeyframeMatchingAssociation::initialised(KeyframeId reference, KeyframeId current, bool adjusted) {
    reference_.map_keyframe = reference;
    current_.map_keyframe = current;
    if (adjusted) reference_.T_w_c = c_.map.keyframe(reference)->T_w_c;
}

void KeyframeMatchingAssociation::remember_descriptor(PointId id, int feature) {
    point_descriptors_[id] = current_.features.descriptors.row(feature).clone();
}

void KeyframeMatchingAssociation::forget_lost_points() {
    // Points removed by the adjustment or gone with the oldest keyframe no longer belong to the reference.
    for (PointId& id : reference_.points) {
        if (id != kNoPoint && c_.map.point(id) == nullptr) id = kNoPoint;
    }
    for (auto it = point_descriptors_.begin(); it != point_descriptors_.end();) {
        it = c_.map.point(it->first) == nullptr ? point_descriptors_.erase(it) : std::next(it);
    }
}

MapCorrespondences KeyframeMatchingAssociation::map_correspondences(const Pose& predicted_T_w_c) {
    // The rotation from the reference comes first: with no baseline, PnP's failure is an in-place turn.
    c_.rotation.estimate(pairs_.reference_bearings, pairs_.current_bearings, rotation_estimate_);
    no_baseline_ = c_.rotation.is_rotation_only(rotation_estimate_);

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
        const MapPoint* point = c_.map.point(id);
        if (point == nullptr) continue;
        const auto pixel = c_.camera.project(T_c_w * point->p_w);
        if (!pixel || pixel->x() < 0 || pixel->y() < 0 || pixel->x() >= c_.camera.width() ||
            pixel->y() >= c_.camera.height()) {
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
                add(guided_ids_[m.queryIdx], *c_.map.point(guided_ids_[m.queryIdx]), m.trainIdx);
            }
        }
    }
    // And the reference's points among the descriptor matches, which hold when the prediction is off.
    for (int k = 0; k < pairs_.size(); ++k) {
        const PointId id = reference_.points[pairs_.reference_index[k]];
        if (id == kNoPoint) continue;
        if (const MapPoint* point = c_.map.point(id)) add(id, *point, pairs_.current_index[k]);
    }
    return {pnp_points_, pnp_bearings_, pairs_.size()};
}

void KeyframeMatchingAssociation::pose_inliers(const std::vector<unsigned char>& inlier_mask) {
    for (std::size_t j = 0; j < pnp_feature_.size(); ++j) {
        if (inlier_mask[j]) current_.points[pnp_feature_[j]] = pnp_point_ids_[j];
        points_[pnp_feature_[j]].status = inlier_mask[j] ? PointStatus::inlier : PointStatus::outlier;
    }
}

std::optional<RotationOnlyPose> KeyframeMatchingAssociation::rotation_only_pose() {
    if (!no_baseline_) return std::nullopt;
    // An in-place turn (or no motion): the rotation from the reference, its position kept.
    const Pose T_cur_ref(rotation_estimate_.R_cur_ref, Eigen::Vector3d::Zero());
    carry_reference_forward(
        std::vector<unsigned char>(rotation_estimate_.inlier_mask.begin(), rotation_estimate_.inlier_mask.end()));
    return RotationOnlyPose{reference_.T_w_c * T_cur_ref.inverse(), rotation_estimate_.inliers};
}

void KeyframeMatchingAssociation::carry_reference_forward(const std::vector<unsigned char>& keep_point_of_pair) {
    for (int k = 0; k < pairs_.size(); ++k) {
        const PointId id = reference_.points[pairs_.reference_index[k]];
        if (keep_point_of_pair[k] && id != kNoPoint && c_.map.point(id) != nullptr) {
            current_.points[pairs_.current_index[k]] = id;
        }
    }
}

AssociationEvidence KeyframeMatchingAssociation::keyframe_evidence(bool tracked, const Pose& T_w_c) const {
    // The median distance of the matches to the keyframe [px], without the rotation since the keyframe when the
    // frame was tracked and vo.keyframe.median_distance_without_rotation is set.
    std::vector<double> distances;
    distances.reserve(pairs_.reference_index.size());
    if (tracked && c_.config.keyframe.median_distance_without_rotation) {
        const Eigen::Matrix3d R_cur_ref = T_w_c.rotation_matrix().transpose() * reference_.T_w_c.rotation_matrix();
        for (int k = 0; k < pairs_.size(); ++k)
            distances.push_back(derotated_distance_px(R_cur_ref, pairs_.reference_bearings[k],
                                                      pairs_.current_bearings[k], c_.focal_px));
    } else {
        for (int k = 0; k < pairs_.size(); ++k) {
            const cv::Point2f d = reference_.features.keypoints[pairs_.reference_index[k]].pt -
                                  current_.features.keypoints[pairs_.current_index[k]].pt;
            distances.push_back(std::hypot(d.x, d.y));
        }
    }
    return {pairs_.size(), median_in_place(distances)};
}

KeyframeOutcome KeyframeMatchingAssociation::make_keyframe(bool rotation_only) {
    KeyframeOutcome outcome;
    outcome.keyframe = true;
    // Without baseline nothing is triangulated: the frame only takes over the reference and its points.
    if (!no_baseline_ && !rotation_only) {
        make_map_keyframe();
        outcome.map_keyframe = current_.map_keyframe;
    }
    std::swap(reference_, current_);
    return outcome;
}

void KeyframeMatchingAssociation::make_map_keyframe() {
    Map& map = c_.map;
    if (!reference_.map_keyframe) {
        // The reference became one during a turn: it joins the map now, with the points it carried.
        reference_.map_keyframe = map.add_keyframe(reference_.T_w_c);
        for (std::size_t i = 0; i < reference_.points.size(); ++i) {
            if (reference_.points[i] != kNoPoint) {
                map.add_observation(reference_.points[i], *reference_.map_keyframe, reference_.bearings[i]);
            }
        }
    }
    current_.map_keyframe = map.add_keyframe(current_.T_w_c);
    for (std::size_t c = 0; c < current_.points.size(); ++c) {
        if (current_.points[c] == kNoPoint) continue;
        map.add_observation(current_.points[c], *current_.map_keyframe, current_.bearings[c]);
        remember_descriptor(current_.points[c], static_cast<int>(c));
    }
    // A new point of pair k, observed by the reference and the current keyframe and by `earlier` when given.
    const auto add_point = [this, &map](const Eigen::Vector3d& p_w, const Sighting* earlier, int k) {
        const PointId id = map.add_point(p_w);
        if (earlier != nullptr) map.add_observation(id, earlier->keyframe, earlier->bearing);
        map.add_observation(id, *reference_.map_keyframe, pairs_.reference_bearings[k]);
        map.add_observation(id, *current_.map_keyframe, pairs_.current_bearings[k]);
        current_.points[pairs_.current_index[k]] = id;
        remember_descriptor(id, pairs_.current_index[k]);
    };
    const TriangulationConfig& triangulation = c_.config.motion.triangulation;
    const double max_error_rad = triangulation.max_error_px / c_.focal_px;
    const Pose T_ref_w = reference_.T_w_c.inverse();
    for (int k = 0; k < pairs_.size(); ++k) {
        const int c = pairs_.current_index[k];
        const int r = pairs_.reference_index[k];
        // Pairs whose reference feature has a point are either tracked already or a PnP outlier: neither is
        // triangulated again.
        if (current_.points[c] != kNoPoint || reference_.points[r] != kNoPoint) continue;
        // A feature seen since an earlier keyframe is triangulated from there: rejecting far points for their
        // measured angle over one keyframe's baseline keeps those whose noise made them look nearer, and nearer
        // points shrink the next poses' steps (docs/decisions.md). The reference's own bearing must agree with the
        // point, so a chain that slid onto another feature is not used.
        const std::optional<Sighting>& earlier = reference_.first_sighting[r];
        const Keyframe* origin = earlier ? map.keyframe(earlier->keyframe) : nullptr;
        if (origin != nullptr) {
            const TriangulatedPoint point = triangulate(origin->T_w_c, current_.T_w_c, earlier->bearing,
                                                        pairs_.current_bearings[k], triangulation, c_.focal_px);
            if (point.check == TriangulationCheck::ok &&
                angle_between(T_ref_w * point.p_w, pairs_.reference_bearings[k]) <= max_error_rad) {
                add_point(point.p_w, &*earlier, k);
                continue;
            }
        }
        const TriangulatedPoint point = triangulate(reference_.T_w_c, current_.T_w_c, pairs_.reference_bearings[k],
                                                    pairs_.current_bearings[k], triangulation, c_.focal_px);
        if (point.check != TriangulationCheck::ok) {
            current_.first_sighting[c] =
                origin != nullptr ? earlier : Sighting{*reference_.map_keyframe, pairs_.reference_bearings[k]};
            continue;
        }
        add_point(point.p_w, nullptr, k);
    }
}

}  // namespace

std::unique_ptr<Association> make_keyframe_matching_association(OdometryContext context) {
    return std::make_unique<KeyframeMatchingAssociation>(context);
}

}  // namespace kuupvo::vo
