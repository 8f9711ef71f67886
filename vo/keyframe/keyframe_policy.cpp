#include "vo/keyframe/keyframe_policy.hpp"

#include <algorithm>

namespace kuupvo::vo {

std::string_view rule_name(KeyframeRule rule) {
    switch (rule) {
        case KeyframeRule::none: return "none";
        case KeyframeRule::firewall_rotation: return "firewall_rotation";
        case KeyframeRule::firewall_matching: return "firewall_matching";
        case KeyframeRule::median_distance: return "median_distance";
        case KeyframeRule::match_ratio: return "match_ratio";
        case KeyframeRule::scale_error: return "scale_error";
        case KeyframeRule::track_length: return "track_length";
        case KeyframeRule::initialisation: return "initialisation";
    }
    return "?";
}

KeyframePolicy::KeyframePolicy(const KeyframeConfig& config, bool peak_share_rule)
    : config_(config), peak_share_rule_(peak_share_rule) {}

void KeyframePolicy::reset() {
    peak_inliers_ = 0;
    frames_since_keyframe_ = 0;
    failed_frames_ = 0;
    translation_count_ = 0;
    translation_next_ = 0;
}

KeyframeDecision KeyframePolicy::fire(KeyframeRule rule) {
    KeyframeDecision d;
    d.new_keyframe = true;
    d.rule = rule;
    d.reset = rule == KeyframeRule::firewall_rotation || rule == KeyframeRule::firewall_matching;
    if (d.reset) {
        reset();
    } else {
        frames_since_keyframe_ = 0;
    }
    return d;
}

void KeyframePolicy::remember_translation(double translation) {
    translations_[static_cast<std::size_t>(translation_next_)] = translation;
    translation_next_ = (translation_next_ + 1) % config_.scale_history;
    translation_count_ = std::min(translation_count_ + 1, config_.scale_history);
}

KeyframeDecision KeyframePolicy::decide(const KeyframeEvidence& e) {
    KeyframeDecision decision = decide_by_rules(e);
    if (!e.translated) return decision;
    peak_inliers_ = std::max(peak_inliers_, e.inlier_matches);
    const bool map_thinned = e.inlier_matches < config_.below_inliers ||
                             (peak_share_rule_ && e.inlier_matches < config_.below_peak_share * peak_inliers_);
    if (!decision.new_keyframe && !decision.reset && map_thinned) {
        // Not a fire(): the track length keeps counting until the keyframe is made.
        decision.new_keyframe = true;
        decision.rule = KeyframeRule::match_ratio;
    }
    return decision;
}

KeyframeDecision KeyframePolicy::decide_by_rules(const KeyframeEvidence& e) {
    ++frames_since_keyframe_;

    // Firewalls first: they override an ordinary keyframe.
    if (e.motion_valid && e.rotation_deg > config_.firewall_rotation_deg) return fire(KeyframeRule::firewall_rotation);
    if (e.matches < config_.min_matches) {
        ++failed_frames_;
        if (failed_frames_ > config_.max_failed_frames) return fire(KeyframeRule::firewall_matching);
        return {};  // nothing to judge a keyframe by
    }
    failed_frames_ = 0;

    if (e.median_distance_px > config_.median_distance_px) return fire(KeyframeRule::median_distance);
    if (e.matches > 0 && static_cast<double>(e.inlier_matches) / e.matches < config_.min_match_ratio)
        return fire(KeyframeRule::match_ratio);
    if (e.motion_valid) {
        // Compared with the mean of the frames before it, so one jump cannot hide in its own average.
        bool jump = false;
        if (translation_count_ >= config_.scale_history) {
            double mean = 0;
            for (int k = 0; k < translation_count_; ++k) mean += translations_[static_cast<std::size_t>(k)];
            mean /= translation_count_;
            jump = mean > 0 && e.translation > config_.scale_error_factor * mean;
        }
        remember_translation(e.translation);
        if (jump) return fire(KeyframeRule::scale_error);
    }
    if (frames_since_keyframe_ >= config_.max_track_length) return fire(KeyframeRule::track_length);
    return {};
}

}  // namespace kuupvo::vo
