#include <doctest/doctest.h>

#include <nlohmann/json.hpp>

#include "common/config/json_visitors.hpp"
#include "vo/keyframe/keyframe_policy.hpp"

namespace vo = kuupvo::vo;

namespace {

/// A frame that fires no rule under the default config.
vo::KeyframeEvidence calm() {
    vo::KeyframeEvidence e;
    e.matches = 200;
    e.inlier_matches = 180;
    e.median_distance_px = 5.0;
    e.motion_valid = true;
    e.rotation_deg = 1.0;
    e.translation = 0.1;
    return e;
}

}  // namespace

TEST_CASE("keyframe policy: calm frames fire nothing") {
    vo::KeyframePolicy policy(vo::KeyframeConfig{}, false);
    for (int i = 0; i < 50; ++i) {
        const vo::KeyframeDecision d = policy.decide(calm());
        CHECK_FALSE(d.new_keyframe);
        CHECK_FALSE(d.reset);
        CHECK(d.rule == vo::KeyframeRule::none);
    }
}

TEST_CASE("keyframe policy: median distance") {
    vo::KeyframePolicy policy(vo::KeyframeConfig{}, false);
    auto e = calm();
    e.median_distance_px = 35.0;  // at the threshold: not yet
    CHECK_FALSE(policy.decide(e).new_keyframe);
    e.median_distance_px = 35.5;
    const auto d = policy.decide(e);
    CHECK(d.new_keyframe);
    CHECK_FALSE(d.reset);
    CHECK(d.rule == vo::KeyframeRule::median_distance);
    CHECK(vo::rule_name(d.rule) == "median_distance");
    CHECK(policy.frames_since_keyframe() == 0);
}

TEST_CASE("keyframe policy: match ratio") {
    vo::KeyframePolicy policy(vo::KeyframeConfig{}, false);
    auto e = calm();
    e.inlier_matches = 20;  // 0.1 of 200: not below
    CHECK_FALSE(policy.decide(e).new_keyframe);
    e.inlier_matches = 19;
    const auto d = policy.decide(e);
    CHECK(d.rule == vo::KeyframeRule::match_ratio);
    CHECK_FALSE(d.reset);
}

TEST_CASE("keyframe policy: scale error waits for a full history, then fires on a jump") {
    vo::KeyframeConfig config;
    config.scale_history = 3;
    config.scale_error_factor = 3.0;
    vo::KeyframePolicy policy(config, false);
    auto jump = calm();
    jump.translation = 10.0;
    CHECK_FALSE(policy.decide(jump).new_keyframe);  // no history yet: nothing to compare with
    policy.reset();
    for (int i = 0; i < 3; ++i) CHECK_FALSE(policy.decide(calm()).new_keyframe);
    auto steady = calm();
    steady.translation = 0.29;  // below 3 x 0.1
    CHECK_FALSE(policy.decide(steady).new_keyframe);
    const auto d = policy.decide(jump);
    CHECK(d.rule == vo::KeyframeRule::scale_error);
    CHECK_FALSE(d.reset);
}

TEST_CASE("keyframe policy: track length") {
    vo::KeyframeConfig config;
    config.max_track_length = 10;
    vo::KeyframePolicy policy(config, false);
    for (int i = 1; i < 10; ++i) CHECK_FALSE(policy.decide(calm()).new_keyframe);
    const auto d = policy.decide(calm());
    CHECK(d.rule == vo::KeyframeRule::track_length);
    CHECK(policy.frames_since_keyframe() == 0);
    for (int i = 1; i < 10; ++i) CHECK_FALSE(policy.decide(calm()).new_keyframe);
    CHECK(policy.decide(calm()).rule == vo::KeyframeRule::track_length);
}

TEST_CASE("keyframe policy: a large rotation is a firewall reset, and overrides other rules") {
    vo::KeyframePolicy policy(vo::KeyframeConfig{}, false);
    auto e = calm();
    e.rotation_deg = 25.0;
    CHECK_FALSE(policy.decide(e).new_keyframe);
    e.rotation_deg = 26.0;
    e.median_distance_px = 100.0;
    const auto d = policy.decide(e);
    CHECK(d.new_keyframe);
    CHECK(d.reset);
    CHECK(d.rule == vo::KeyframeRule::firewall_rotation);
}

TEST_CASE("keyframe policy: a rotation without a motion estimate is not judged") {
    vo::KeyframePolicy policy(vo::KeyframeConfig{}, false);
    auto e = calm();
    e.motion_valid = false;
    e.rotation_deg = 90.0;
    CHECK_FALSE(policy.decide(e).new_keyframe);
}

TEST_CASE("keyframe policy: repeated matching failure is a firewall reset; one good frame clears the count") {
    vo::KeyframeConfig config;
    config.min_matches = 30;
    config.max_failed_frames = 3;
    vo::KeyframePolicy policy(config, false);
    auto failed = calm();
    failed.matches = 29;
    failed.inlier_matches = 0;
    for (int i = 0; i < 3; ++i) CHECK_FALSE(policy.decide(failed).new_keyframe);
    CHECK(policy.failed_frames() == 3);
    CHECK_FALSE(policy.decide(calm()).new_keyframe);
    CHECK(policy.failed_frames() == 0);
    for (int i = 0; i < 3; ++i) CHECK_FALSE(policy.decide(failed).new_keyframe);
    const auto d = policy.decide(failed);
    CHECK(d.reset);
    CHECK(d.rule == vo::KeyframeRule::firewall_matching);
    CHECK(policy.failed_frames() == 0);
}

TEST_CASE("keyframe config: read strictly with full paths, written back whole") {
    namespace cfg = kuupvo::config;
    const auto bad =
        cfg::read(nlohmann::json::parse(R"({"max_track_length": 0})"), vo::KeyframeConfig{}, "vo.keyframe");
    REQUIRE_FALSE(bad.ok());
    CHECK(bad.message() == "vo.keyframe.max_track_length: 0 is not in [1, 100000]");
    const auto good = cfg::read(nlohmann::json::parse(R"({"median_distance_px": 20})"), vo::KeyframeConfig{});
    REQUIRE(good.ok());
    CHECK(good->median_distance_px == 20.0);
    CHECK(cfg::write(vo::KeyframeConfig{}).size() == 11);
}

TEST_CASE(
    "keyframe policy: a frame with a measured translation and fewer pose inliers than below_inliers is a "
    "keyframe (match_ratio); the track length keeps counting until the keyframe is made") {
    vo::KeyframeConfig config;
    config.below_inliers = 100;
    vo::KeyframePolicy policy(config, false);
    auto e = calm();
    e.translated = true;
    e.inlier_matches = 100;  // at the bound: not below
    CHECK_FALSE(policy.decide(e).new_keyframe);
    e.inlier_matches = 99;
    const auto d = policy.decide(e);
    CHECK(d.new_keyframe);
    CHECK_FALSE(d.reset);
    CHECK(d.rule == vo::KeyframeRule::match_ratio);
    CHECK(policy.frames_since_keyframe() == 2);
    e.translated = false;  // a rotation-only pose: nothing to triangulate from, so the rule waits
    CHECK_FALSE(policy.decide(e).new_keyframe);
    config.below_inliers = 0;  // off
    vo::KeyframePolicy off(config, false);
    e.translated = true;
    e.inlier_matches = 60;  // 60 of 200 matches: above min_match_ratio
    CHECK_FALSE(off.decide(e).new_keyframe);
}

TEST_CASE(
    "keyframe policy: below_peak_share applies only where the association's rules say, against the most "
    "inliers since the last keyframe made") {
    vo::KeyframeConfig config;
    config.below_inliers = 0;
    config.below_peak_share = 0.4;
    vo::KeyframePolicy tracks(config, true), matching(config, false);
    auto e = calm();
    e.translated = true;
    e.inlier_matches = 180;
    CHECK_FALSE(tracks.decide(e).new_keyframe);
    CHECK_FALSE(matching.decide(e).new_keyframe);
    e.inlier_matches = 72;  // 0.4 of the peak: not below
    CHECK_FALSE(tracks.decide(e).new_keyframe);
    e.inlier_matches = 71;
    CHECK(tracks.decide(e).rule == vo::KeyframeRule::match_ratio);
    CHECK_FALSE(matching.decide(e).new_keyframe);
    // Once the keyframe is made, the peak starts from the next frames; a reset does the same.
    tracks.keyframe_made();
    CHECK_FALSE(tracks.decide(e).new_keyframe);
    e.inlier_matches = 28;  // below 0.4 of 71
    CHECK(tracks.decide(e).new_keyframe);
    tracks.reset();
    CHECK_FALSE(tracks.decide(e).new_keyframe);
    // A rotation-only frame does not raise the peak.
    e.translated = false;
    e.inlier_matches = 180;
    tracks.decide(e);
    e.translated = true;
    e.inlier_matches = 27;
    CHECK_FALSE(tracks.decide(e).new_keyframe);
}
