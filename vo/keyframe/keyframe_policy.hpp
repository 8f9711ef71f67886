#pragma once
// When a frame becomes the new reference keyframe, and when it also starts a new sequence (a 'firewall' reset, as
// Nister's firewalls in the thesis, section 3.3.4). The rules, in the order they are checked:
//   firewall (reset):  rotation     the last motion estimate turned by more than vo.keyframe.firewall_rotation_deg
//                      matching     more than vo.keyframe.max_failed_frames frames in a row had too few matches
//   keyframe:          median_distance  median pixel distance of the matches to the keyframe exceeds a threshold
//                                       (by default with the rotation since the keyframe taken out: the parallax)
//                      match_ratio      inlier matches / all matches fell below a threshold; or, for a frame
//                                       with a measured translation, its pose's inliers fell below
//                                       vo.keyframe.below_inliers or (feature tracks) below below_peak_share of
//                                       the most since the last keyframe: the map thins out, and new points must
//                                       be triangulated before it runs out
//                      scale_error      this frame's translation exceeds the recent mean by a factor
//                      track_length     too many frames since the keyframe
// The decision names the rule that fired, for the Odometry output.
//
// Per frame:  const KeyframeDecision d = policy.decide(evidence);  after acting on it the policy is already updated
// (a keyframe resets the track length, a reset also the failure counter and the translation history); when the
// pipeline then makes the keyframe, policy.keyframe_made() starts the inlier peak anew.
#include <array>
#include <cstddef>
#include <string_view>

#include "common/config/schema.hpp"

namespace kuupvo::vo {

/// The "vo.keyframe" block; each key's meaning, unit and range are in describe() below.
struct KeyframeConfig {
    double median_distance_px = 35.0;
    bool median_distance_without_rotation = true;
    double min_match_ratio = 0.1;
    double scale_error_factor = 3.0;
    int scale_history = 5;
    int max_track_length = 120;
    double firewall_rotation_deg = 25.0;
    int min_matches = 30;
    int max_failed_frames = 5;
    int below_inliers = 100;
    double below_peak_share = 0.4;
};

template <class V>
void describe(V& v, KeyframeConfig& c) {
    v.field("median_distance_px", c.median_distance_px, config::Range<double>{1e-3, 10000.0},
            config::Doc("new keyframe when the median pixel distance of the matches to the keyframe exceeds this")
                .unit("px"));
    v.field("median_distance_without_rotation", c.median_distance_without_rotation,
            config::Doc("that distance counts only what the translation moved each match: the angle between its "
                        "bearing and its keyframe bearing turned by the rotation since the keyframe, times the focal "
                        "length. A turn alone then makes no keyframe (it gives no baseline to triangulate), while the "
                        "map's thinning still does (`min_match_ratio`, `below_inliers`); `false`: the raw pixel "
                        "distance, as in the thesis, which makes a keyframe at every frame of a turn")
                .tuned_on("kuupvo-synth pinhole square"));
    v.field("min_match_ratio", c.min_match_ratio, config::Range<double>{0.0, 1.0},
            config::Doc("new keyframe when inlier matches / all matches falls below this"));
    v.field("scale_error_factor", c.scale_error_factor, config::Range<double>{1.0, 1000.0},
            config::Doc("new keyframe when this frame's translation exceeds the recent mean this many times"));
    // 1000 at most: KeyframePolicy keeps the history in a fixed ring of that size.
    v.field("scale_history", c.scale_history, config::Range<int>{1, 1000},
            config::Doc("frames in that recent mean (the rule waits for a full history)"));
    v.field("max_track_length", c.max_track_length, config::Range<int>{1, 100000},
            config::Doc("new keyframe after this many frames since the last one"));
    v.field("firewall_rotation_deg", c.firewall_rotation_deg, config::Range<double>{1e-3, 180.0},
            config::Doc("firewall reset when one motion estimate rotates more than this").unit("deg"));
    v.field("min_matches", c.min_matches, config::Range<int>{0, 100000},
            config::Doc("fewer matches than this is a failed frame"));
    v.field("max_failed_frames", c.max_failed_frames, config::Range<int>{0, 100000},
            config::Doc("firewall reset when more failed frames than this come in a row"));
    v.field("below_inliers", c.below_inliers, config::Range<int>{0, 100000},
            config::Doc("a frame with a measured translation (not rotation-only) whose pose has fewer inliers than "
                        "this becomes a keyframe (reported as the `match_ratio` rule), so that new points are "
                        "triangulated before the map runs out under fast motion; 0 disables it"));
    v.field("below_peak_share", c.below_peak_share, config::Range<double>{0.0, 1.0},
            config::Doc("`feature_tracks`: a frame with a measured translation whose pose's inliers fell below "
                        "this share of the most any frame had since the last keyframe becomes a keyframe (reported "
                        "as the `match_ratio` rule); 0 disables it. The median pixel distance misses the moment on "
                        "a slow forward drive: the tracks that moved far leave the image, and the median over the "
                        "ones left stays low while the map thins out")
                .tuned_on("kuupvo-synth fisheye square"));
}

enum class KeyframeRule {
    none,
    firewall_rotation,
    firewall_matching,
    median_distance,
    match_ratio,
    scale_error,
    track_length,
    initialisation,  ///< not a rule of the policy: the two keyframes the map starts from
};
/// How many KeyframeRule values there are (none included): initialisation is the last.
inline constexpr std::size_t kKeyframeRuleCount = static_cast<std::size_t>(KeyframeRule::initialisation) + 1;

std::string_view rule_name(KeyframeRule rule);

/// What the pipeline measured for this frame against the current keyframe.
struct KeyframeEvidence {
    int matches = 0;                ///< matches to the keyframe
    int inlier_matches = 0;         ///< of those, inliers of the motion estimate
    double median_distance_px = 0;  ///< median pixel distance between matched keypoints
    bool motion_valid = false;      ///< a motion estimate exists for this frame (the fields below are set)
    double rotation_deg = 0;        ///< rotation angle of the last motion estimate [deg]
    double translation = 0;         ///< translation length of this frame's motion from the last frame [map units]
    bool translated = false;        ///< the pose has a measured translation (not rotation-only)
};

struct KeyframeDecision {
    bool new_keyframe = false;
    bool reset = false;  ///< a firewall: start a new sequence from the last good pose
    KeyframeRule rule = KeyframeRule::none;
};

class KeyframePolicy {
public:
    /// `peak_share_rule`: vo.keyframe.below_peak_share applies (the association's rules say so).
    KeyframePolicy(const KeyframeConfig& config, bool peak_share_rule);

    KeyframeDecision decide(const KeyframeEvidence& evidence);
    /// The pipeline made the frame a keyframe: the inlier peak starts anew.
    void keyframe_made() { peak_inliers_ = 0; }
    /// Forgets the history, as at start-up.
    void reset();

    int frames_since_keyframe() const { return frames_since_keyframe_; }
    int failed_frames() const { return failed_frames_; }

private:
    /// The thesis's rules and the firewalls, in their order.
    KeyframeDecision decide_by_rules(const KeyframeEvidence& evidence);
    KeyframeDecision fire(KeyframeRule rule);
    void remember_translation(double translation);

    KeyframeConfig config_;
    bool peak_share_rule_;
    int peak_inliers_ = 0;  // the most pose inliers of a translated frame since the last keyframe
    int frames_since_keyframe_ = 0;
    int failed_frames_ = 0;
    std::array<double, 1000>
        translations_{};  // ring of the last scale_history translations (1000 is the key's maximum)
    int translation_count_ = 0;
    int translation_next_ = 0;
};

}  // namespace kuupvo::vo
