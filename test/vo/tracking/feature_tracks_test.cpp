#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "test/support/test_cameras.hpp"
#include "vo/features/front_end_factory.hpp"
#include "vo/matching/descriptor_matcher.hpp"
#include "vo/tracking/feature_tracks.hpp"

namespace {

/// A 1226x370 view (KITTI's size) of a blurred-noise texture, moved left by `shift_px` per `frame`.
cv::Mat shifted_view(int frame, int shift_px) {
    static const cv::Mat texture = [] {
        cv::Mat noise(370, 1226 + 4 * 150, CV_8UC1);
        cv::RNG rng(7);
        rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
        cv::GaussianBlur(noise, noise, cv::Size(0, 0), 2.0);
        cv::normalize(noise, noise, 0, 255, cv::NORM_MINMAX);
        return noise;
    }();
    return texture(cv::Rect(frame * shift_px, 0, 1226, 370)).clone();
}

/// Feature tracks on a KLT front-end of `features` (its type set to klt), through KITTI's camera.
struct KltTracks {
    explicit KltTracks(kuupvo::vo::FeaturesConfig features) {
        features.type = kuupvo::vo::FrontEndType::klt;
        auto made = kuupvo::vo::create_front_end(features);
        REQUIRE(made.ok());
        front_end = std::move(*made);
        auto made_matcher = kuupvo::vo::DescriptorMatcher::create(matching);
        REQUIRE(made_matcher.ok());
        matcher.emplace(std::move(*made_matcher));
        tracks.emplace(*front_end, *matcher, matching, camera, features.grid, 10.0);
    }
    kuupvo::vo::MatchingConfig matching;
    kuupvo::vo::CameraModel camera = kuupvo::test::kitti_camera();
    std::unique_ptr<kuupvo::vo::FeatureFrontEnd> front_end;
    std::optional<kuupvo::vo::DescriptorMatcher> matcher;
    std::optional<kuupvo::vo::FeatureTracks> tracks;
};

}  // namespace

TEST_CASE(
    "feature tracks: a track born in the last frame starts from its neighbours' flow, beyond the reach of "
    "the search without a guess") {
    // 150 px per frame: more than the full pyramid search reaches (about 90 px with 11 px windows over 5 levels),
    // so only a guess finds a point again.
    constexpr int kShift = 150;
    KltTracks klt{kuupvo::vo::FeaturesConfig{}};
    kuupvo::vo::FeatureTracks& tracks = *klt.tracks;
    const cv::Point2f flow(-kShift, 0);
    const auto flows_right = [&](const kuupvo::vo::Track& t) {
        return std::hypot(t.flow.x - flow.x, t.flow.y - flow.y) < 0.5;
    };

    // Frame 0: a few hundred tracks. Frame 1: each predicted (as its map point's projection would be), so each goes
    // on, and new ones are born in the gaps between them.
    REQUIRE(tracks.find(shifted_view(0, kShift), 500, {}).ok());
    std::vector<cv::Point2f> predicted;
    for (const auto& t : tracks.tracks()) predicted.push_back(t.pixel + flow);
    REQUIRE(tracks.find(shifted_view(1, kShift), 1500, predicted).ok());
    std::size_t aged = 0, newborn = 0;
    for (const auto& t : tracks.tracks()) {
        if (t.age == 1 && flows_right(t)) ++aged;
        // Those that stay in view, and whose cell's older tracks are not all new content coming in at the right.
        if (t.age == 0 && t.pixel.x >= kShift + 10 && t.pixel.x < 1226 - kShift) ++newborn;
    }
    REQUIRE(aged > 300);
    REQUIRE(newborn > 300);

    // Frame 2, without predictions: the older tracks go on from their own flow, the newborn ones from their
    // neighbours'; without that they would have no guess at all.
    const float nan = std::numeric_limits<float>::quiet_NaN();
    REQUIRE(tracks
                .find(shifted_view(2, kShift), 1500,
                      std::vector<cv::Point2f>(tracks.tracks().size(), cv::Point2f(nan, nan)))
                .ok());
    std::size_t newborn_continued = 0;
    for (const auto& t : tracks.tracks())
        if (t.age == 1 && flows_right(t)) ++newborn_continued;
    MESSAGE(newborn_continued, " of ", newborn, " tracks born in frame 1 continued rightly into frame 2");
    // About 80 % here; none without the neighbours' flow. The rest were born in a cell with fewer than three older
    // tracks (500 tracks over 120 cells), which gives no guess.
    CHECK(newborn_continued >= newborn * 3 / 4);
}

TEST_CASE("feature tracks: new KLT corners go to the grid cells that hold fewer tracks than their cap") {
    // Two cells, left and right, each capped at half of the 400 tracks. Frame 0 has texture only on the left, so
    // its tracks are all there. In frame 1 the right half has texture too, of less contrast (weaker corners): a
    // refill by corner strength alone would give the left cell more than its cap.
    kuupvo::vo::FeaturesConfig features;
    features.max_features = 400;
    features.grid.cols = 2;
    features.grid.rows = 1;
    KltTracks klt(features);
    kuupvo::vo::FeatureTracks& tracks = *klt.tracks;

    const cv::Mat view = shifted_view(0, 0);
    const cv::Rect right(view.cols / 2, 0, view.cols - view.cols / 2, view.rows);
    cv::Mat left_only = view.clone();
    left_only(right).setTo(128);
    cv::Mat both = view.clone();
    both(right).convertTo(both(right), CV_8UC1, 0.5, 64);
    const auto count = [&] {
        int left = 0, right_count = 0;
        for (const auto& t : tracks.tracks()) (t.pixel.x < view.cols / 2 ? left : right_count) += 1;
        return std::pair<int, int>(left, right_count);
    };

    REQUIRE(tracks.find(left_only, 400, {}).ok());
    const auto [left0, right0] = count();
    REQUIRE(left0 == 200);
    REQUIRE(right0 == 0);
    REQUIRE(tracks.find(both, 400, {}).ok());
    const auto [left1, right1] = count();
    MESSAGE("frame 1: ", left1, " tracks on the left, ", right1, " on the right");
    CHECK(left1 <= 200);
    CHECK(right1 == 200);
}
