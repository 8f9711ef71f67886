#include <doctest/doctest.h>

#include <cmath>
#include <limits>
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

}  // namespace

TEST_CASE("feature tracks: a track born in the last frame starts from its neighbours' flow, beyond the reach of "
          "the search without a guess") {
    // 150 px per frame: more than the full pyramid search reaches (about 90 px with 11 px windows over 5 levels),
    // so only a guess finds a point again.
    constexpr int kShift = 150;
    kuupvo::vo::FeaturesConfig features;
    features.type = kuupvo::vo::FrontEndType::klt;
    auto front_end = kuupvo::vo::create_front_end(features);
    REQUIRE(front_end.ok());
    const kuupvo::vo::MatchingConfig matching;
    const auto matcher = kuupvo::vo::DescriptorMatcher::create(matching);
    REQUIRE(matcher.ok());
    const kuupvo::vo::CameraModel camera = kuupvo::test::kitti_camera();
    kuupvo::vo::FeatureTracks tracks(**front_end, *matcher, matching, camera, 10.0);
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
    REQUIRE(tracks.find(shifted_view(2, kShift), 1500,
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
