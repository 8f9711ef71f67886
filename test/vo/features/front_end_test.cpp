#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <map>
#include <numeric>
#include <tuple>
#include <utility>

#include <kuupvo/build_features.hpp>
#include <opencv2/imgproc.hpp>

#include "common/config/json_visitors.hpp"
#include "test/vo/features/kitti_frames.hpp"
#include "vo/features/front_end_factory.hpp"
#include "vo/features/grid_bucketing.hpp"

using kuupvo::vo::Features;
using kuupvo::vo::FeaturesConfig;
using kuupvo::vo::FrontEndType;
using kuupvo::vo::GridConfig;

namespace {

FeaturesConfig config_for(FrontEndType type) {
    FeaturesConfig c;
    c.type = type;
    return c;
}

/// How many features fall in each cell of `grid` over the image.
std::vector<int> cell_counts(const Features& f, cv::Size size, const GridConfig& grid) {
    std::vector<int> counts(static_cast<std::size_t>(grid.cols * grid.rows), 0);
    for (const auto& k : f.keypoints) {
        const int col = std::min(static_cast<int>(k.pt.x * grid.cols / size.width), grid.cols - 1);
        const int row = std::min(static_cast<int>(k.pt.y * grid.rows / size.height), grid.rows - 1);
        ++counts[static_cast<std::size_t>(row * grid.cols + col)];
    }
    return counts;
}

const std::vector<FrontEndType> kAvailable = {FrontEndType::orb, FrontEndType::sift, FrontEndType::akaze,
                                              FrontEndType::brisk, FrontEndType::klt};

// The corners `front_end` detects in `image`, as points to track.
std::vector<cv::Point2f> detected_points(kuupvo::vo::FeatureFrontEnd& front_end, const cv::Mat& image) {
    Features features;
    REQUIRE(front_end.detect(image, cv::Mat(), features).ok());
    std::vector<cv::Point2f> points;
    cv::KeyPoint::convert(features.keypoints, points);
    return points;
}

}  // namespace

TEST_CASE("features: every front-end finds features spread over the grid of a KITTI frame" *
          doctest::skip(!kuupvo::test::has_kitti())) {
    const cv::Mat image = kuupvo::test::kitti_frame(0);
    REQUIRE_FALSE(image.empty());
    for (FrontEndType type : kAvailable) {
        const FeaturesConfig config = config_for(type);
        auto front_end = kuupvo::vo::create_front_end(config);
        REQUIRE(front_end.ok());
        CAPTURE(std::string((*front_end)->name()));
        const Features& features = kuupvo::test::kitti_features(type, 0);
        const auto counts = cell_counts(features, image.size(), config.grid);
        const int cap = (config.max_features + 47) / 48;
        const auto covered = std::count_if(counts.begin(), counts.end(), [](int n) { return n > 0; });
        CHECK(features.keypoints.size() >= 800);
        CHECK(features.keypoints.size() <= 1500);
        CHECK(*std::max_element(counts.begin(), counts.end()) <= cap);
        CHECK(covered >= 42);  // of 48 cells: clear sky and the border ORB cannot describe stay empty
        const bool tracks = type == FrontEndType::klt;
        CHECK(((*front_end)->tracker() != nullptr) == tracks);
        if (tracks) {
            CHECK(features.descriptors.empty());
        } else {
            CHECK(features.descriptors.rows == static_cast<int>(features.keypoints.size()));
            CHECK(features.binary == (type != FrontEndType::sift));
            CHECK(features.descriptors.type() == (features.binary ? CV_8U : CV_32F));
        }
    }
}

TEST_CASE("features: the grid spreads ORB features that would otherwise crowd" *
          doctest::skip(!kuupvo::test::has_kitti())) {
    const cv::Mat image = kuupvo::test::kitti_frame(0);
    FeaturesConfig gridded = config_for(FrontEndType::orb), free = gridded;
    free.grid.enabled = false;
    const Features& with_grid = kuupvo::test::kitti_features(FrontEndType::orb, 0);
    Features without_grid;
    REQUIRE((*kuupvo::vo::create_front_end(free))->detect(image, cv::Mat(), without_grid).ok());
    const auto a = cell_counts(with_grid, image.size(), gridded.grid);
    const auto b = cell_counts(without_grid, image.size(), gridded.grid);
    const auto covered = [](const std::vector<int>& c) {
        return std::count_if(c.begin(), c.end(), [](int n) { return n > 0; });
    };
    MESSAGE("ORB cells covered with grid: ", covered(a), ", without: ", covered(b), "; fullest cell ",
            *std::max_element(a.begin(), a.end()), " vs ", *std::max_element(b.begin(), b.end()));
    CHECK(covered(a) > covered(b));
    CHECK(*std::max_element(b.begin(), b.end()) > 2 * *std::max_element(a.begin(), a.end()));
}

// Also at a 19 px patch: the orientation's disc is then 19 columns wide, and its last chunk of eight overlaps the one
// before (at 31 px it covers columns 0..15 of -15..15 and ends at the disc's edge).
TEST_CASE("features: ORB's own corners are cv::ORB's, bucketed, with the same orientations and descriptors" *
          doctest::skip(!kuupvo::test::has_kitti())) {
    for (int patch : {31, 19}) {
        CAPTURE(patch);
        FeaturesConfig config = config_for(FrontEndType::orb);
        config.orb.edge_threshold = patch;
        const kuupvo::vo::OrbConfig& c = config.orb;
        auto front_end = kuupvo::vo::create_front_end(config);
        REQUIRE_MESSAGE(front_end.ok(), front_end.message());
        for (int frame : {0, 25}) {
            CAPTURE(frame);
            const cv::Mat image = kuupvo::test::kitti_frame(frame);
            Features ours;
            REQUIRE((*front_end)->detect(image, cv::Mat(), ours).ok());
            // cv::ORB detecting the candidates itself, then the same grid and description.
            auto orb = cv::ORB::create(kuupvo::vo::detector_budget(config.grid, config.max_features),
                                       static_cast<float>(c.scale_factor), c.n_levels, c.edge_threshold, 0, 2,
                                       cv::ORB::HARRIS_SCORE, c.edge_threshold, c.fast_threshold);
            std::vector<cv::KeyPoint> theirs;
            orb->detect(image, theirs);
            kuupvo::vo::bucket_keypoints(theirs, image.size(), config.grid, config.max_features);
            cv::Mat their_descriptors;
            orb->compute(image, theirs, their_descriptors);
            REQUIRE(ours.keypoints.size() == theirs.size());
            CHECK(ours.keypoints.size() > 1000);
            // The same set; the order may differ among corners of equal strength.
            std::map<std::tuple<int, float, float>, int> index_of_theirs;
            for (int i = 0; i < static_cast<int>(theirs.size()); ++i) {
                const auto& k = theirs[static_cast<std::size_t>(i)];
                index_of_theirs[{k.octave, k.pt.x, k.pt.y}] = i;
            }
            int same = 0, same_descriptor = 0;
            float worst_angle = 0;
            for (int i = 0; i < static_cast<int>(ours.keypoints.size()); ++i) {
                const auto& k = ours.keypoints[static_cast<std::size_t>(i)];
                const auto found = index_of_theirs.find({k.octave, k.pt.x, k.pt.y});
                if (found == index_of_theirs.end()) continue;
                ++same;
                const cv::KeyPoint& their = theirs[static_cast<std::size_t>(found->second)];
                worst_angle = std::max(worst_angle, std::abs(k.angle - their.angle));
                same_descriptor +=
                    cv::norm(ours.descriptors.row(i), their_descriptors.row(found->second), cv::NORM_HAMMING) == 0;
            }
            CHECK(same == static_cast<int>(theirs.size()));
            CHECK(same_descriptor == same);
            CHECK(worst_angle == 0.f);
        }
    }
}

TEST_CASE("features: no feature is found where the mask is zero" * doctest::skip(!kuupvo::test::has_kitti())) {
    const cv::Mat image = kuupvo::test::kitti_frame(0);
    cv::Mat mask(image.size(), CV_8UC1, cv::Scalar(255));
    mask.colRange(0, image.cols / 2).setTo(0);
    // One front-end of each way to detect: its own corners (orb), describe after bucketing (brisk), in one pass
    // (akaze), corners (klt).
    for (FrontEndType type : {FrontEndType::orb, FrontEndType::brisk, FrontEndType::akaze, FrontEndType::klt}) {
        auto front_end = kuupvo::vo::create_front_end(config_for(type));
        REQUIRE(front_end.ok());
        CAPTURE(std::string((*front_end)->name()));
        Features features;
        REQUIRE((*front_end)->detect(image, mask, features).ok());
        CHECK(features.keypoints.size() > 300);
        float leftmost = 1e9f;
        for (const auto& k : features.keypoints) leftmost = std::min(leftmost, k.pt.x);
        CHECK(leftmost >= image.cols / 2 - 1);
    }
}

TEST_CASE("features: bucketing keeps the strongest per cell, up to the total") {
    // Four cells of a 2x2 grid over 100x100; cell (0,0) holds five keypoints, the others one each.
    std::vector<cv::KeyPoint> keypoints;
    for (int i = 0; i < 5; ++i) keypoints.emplace_back(cv::Point2f(10.f + i, 10.f), 1.f, -1.f, static_cast<float>(i));
    keypoints.emplace_back(cv::Point2f(80, 10), 1.f, -1.f, 0.5f);
    keypoints.emplace_back(cv::Point2f(10, 80), 1.f, -1.f, 0.25f);
    keypoints.emplace_back(cv::Point2f(99.9f, 99.9f), 1.f, -1.f, 0.125f);
    GridConfig grid;
    grid.cols = grid.rows = 2;
    grid.max_per_cell = 2;
    auto kept = keypoints;
    kuupvo::vo::bucket_keypoints(kept, {100, 100}, grid, 100);
    REQUIRE(kept.size() == 5);
    CHECK(kept[0].response == 4.f);  // strongest first
    CHECK(kept[1].response == 3.f);
    CHECK(kept[2].response == 0.5f);
    CHECK(kept[4].response == 0.125f);
    kept = keypoints;
    kuupvo::vo::bucket_keypoints(kept, {100, 100}, grid, 3);
    CHECK(kept.size() == 3);
    // max_per_cell 0: the total shared out over the cells, rounded up (7 / 4 -> 2).
    grid.max_per_cell = 0;
    kept = keypoints;
    kuupvo::vo::bucket_keypoints(kept, {100, 100}, grid, 7);
    CHECK(kept.size() == 5);
    grid.enabled = false;
    kept = keypoints;
    kuupvo::vo::bucket_keypoints(kept, {100, 100}, grid, 3);
    REQUIRE(kept.size() == 3);
    CHECK(kept[2].response == 2.f);
    CHECK(kuupvo::vo::detector_budget(grid, 1000) == 1000);
    grid.enabled = true;
    grid.oversample = 2.5;
    CHECK(kuupvo::vo::detector_budget(grid, 1000) == 2500);
}

TEST_CASE("features: bucketing ranks by falling response as a stable sort does, ties and negatives included") {
    // Harris responses are negative at edges; candidates tie (every fifth takes an earlier one's response); -0 and
    // +0 are one response; every third lies within a few hundred units in the last place of +-1, so that they differ
    // in their lowest byte only; the rest anywhere.
    cv::RNG rng(3);
    std::vector<cv::KeyPoint> keypoints;
    for (int i = 0; i < 3000; ++i) {
        float response = rng.uniform(-5.f, 5.f) * std::pow(10.f, static_cast<float>(rng.uniform(-3, 3)));
        if (i % 3 == 0) {
            const std::uint32_t one = i % 2 == 0 ? 0x3f800000u : 0xbf800000u;  // the bits of +1 and -1
            const std::uint32_t bits = one + static_cast<std::uint32_t>(rng.uniform(0, 300));
            std::memcpy(&response, &bits, sizeof(response));
        }
        if (i % 7 == 0) response = i % 2 == 0 ? 0.f : -0.f;
        if (i % 5 == 0 && i > 0) response = keypoints[static_cast<std::size_t>(rng.uniform(0, i))].response;
        keypoints.emplace_back(cv::Point2f(rng.uniform(0.f, 640.f), rng.uniform(0.f, 480.f)), 7.f, -1.f, response);
    }
    std::vector<int> expected(keypoints.size());
    std::iota(expected.begin(), expected.end(), 0);
    std::stable_sort(expected.begin(), expected.end(), [&keypoints](int a, int b) {
        return keypoints[static_cast<std::size_t>(a)].response > keypoints[static_cast<std::size_t>(b)].response;
    });
    GridConfig grid;
    grid.enabled = false;
    std::vector<int> kept;
    kuupvo::vo::bucket_indices(keypoints, {640, 480}, grid, 3000, kept);
    CHECK(kept == expected);
    // With the grid, each cell keeps its first ones in that order, up to the total.
    grid.enabled = true;
    grid.cols = 4;
    grid.rows = 3;
    // A total the cells can fill (they are ranked a chunk at a time: 1000, then the rest) and one they cannot
    // (every chunk up to the last).
    for (const auto& [cap, total] : {std::pair{20, 100}, std::pair{5, 500}}) {
        CAPTURE(cap);
        grid.max_per_cell = cap;
        kuupvo::vo::bucket_indices(keypoints, {640, 480}, grid, total, kept);
        std::vector<int> per_cell(12, 0), expected_kept;
        for (const int i : expected) {
            if (static_cast<int>(expected_kept.size()) == total) break;
            int& n = per_cell[static_cast<std::size_t>(
                kuupvo::vo::grid_cell(keypoints[static_cast<std::size_t>(i)].pt, {640, 480}, grid))];
            if (n < cap) {
                ++n;
                expected_kept.push_back(i);
            }
        }
        CHECK(kept == expected_kept);
    }
}

TEST_CASE("features: KLT follows corners into the next KITTI frame consistently with one epipolar geometry" *
          doctest::skip(!kuupvo::test::has_kitti())) {
    const cv::Mat first = kuupvo::test::kitti_frame(0), second = kuupvo::test::kitti_frame(1);
    for (auto corners : {kuupvo::vo::CornerType::fast, kuupvo::vo::CornerType::shi_tomasi}) {
        FeaturesConfig config = config_for(FrontEndType::klt);
        config.klt.corners = corners;
        auto front_end = kuupvo::vo::create_front_end(config);
        REQUIRE(front_end.ok());
        const std::vector<cv::Point2f> points = detected_points(**front_end, first);
        kuupvo::vo::TrackedPoints tracked;
        auto* tracker = (*front_end)->tracker();
        REQUIRE(tracker != nullptr);

        // The first image has none before it: every point is lost.
        REQUIRE(tracker->track(first, points, {}, tracked).ok());
        REQUIRE(tracked.points.size() == points.size());
        CHECK(std::count(tracked.found.begin(), tracked.found.end(), 1) == 0);

        // Into the same image, every point stays where it is.
        REQUIRE(tracker->track(first, points, {}, tracked).ok());
        REQUIRE(tracked.points.size() == points.size());
        double worst = 0;
        for (std::size_t i = 0; i < points.size(); ++i)
            if (tracked.found[i]) worst = std::max(worst, cv::norm(tracked.points[i] - points[i]));
        CHECK(std::count(tracked.found.begin(), tracked.found.end(), 1) >= 0.95 * points.size());
        CHECK(worst < 0.05);

        // Into the next frame (the car moved 1.2 m): most are found, and those agree with one motion.
        REQUIRE(tracker->track(second, points, {}, tracked).ok());
        std::vector<cv::Point2f> a, b;
        for (std::size_t i = 0; i < points.size(); ++i) {
            if (!tracked.found[i]) continue;
            a.push_back(points[i]);
            b.push_back(tracked.points[i]);
        }
        const double found_share = static_cast<double>(a.size()) / static_cast<double>(points.size());
        const double inliers = kuupvo::test::epipolar_inlier_share(a, b);
        MESSAGE("KLT ", kuupvo::config::name_of(corners, kuupvo::vo::kCornerNames), ": ", points.size(),
                " corners, found ", found_share, ", epipolar inliers ", inliers);
        CHECK(found_share > 0.6);
        CHECK(inliers > 0.93);

        // Without the backward check more points pass, the wrong ones among them.
        config.klt.forward_backward_px = 0;
        auto unchecked = kuupvo::vo::create_front_end(config);
        REQUIRE(unchecked.ok());
        REQUIRE((*unchecked)->tracker()->track(first, {}, {}, tracked).ok());
        REQUIRE((*unchecked)->tracker()->track(second, points, {}, tracked).ok());
        const auto passed = std::count(tracked.found.begin(), tracked.found.end(), 1);
        CHECK(static_cast<std::size_t>(passed) > a.size());

        // After forget() the tracker has no image to follow the points from.
        (*unchecked)->tracker()->forget();
        REQUIRE((*unchecked)->tracker()->track(second, points, {}, tracked).ok());
        CHECK(std::count(tracked.found.begin(), tracked.found.end(), 1) == 0);
    }
}

TEST_CASE("features: KLT from guesses finds what the full search finds, also when the guesses are wrong" *
          doctest::skip(!kuupvo::test::has_kitti())) {
    const cv::Mat first = kuupvo::test::kitti_frame(0), second = kuupvo::test::kitti_frame(1);
    // One window for both searches: a smaller one settles up to about half a pixel elsewhere on the same feature.
    FeaturesConfig config = config_for(FrontEndType::klt);
    config.klt.guided_window_px = config.klt.window_px;
    auto front_end = kuupvo::vo::create_front_end(config);
    REQUIRE(front_end.ok());
    const std::vector<cv::Point2f> points = detected_points(**front_end, first);
    auto follow = [&](const std::vector<cv::Point2f>& guesses) {
        auto fresh = kuupvo::vo::create_front_end(config);
        REQUIRE(fresh.ok());
        kuupvo::vo::TrackedPoints tracked;
        REQUIRE((*fresh)->tracker()->track(first, {}, {}, tracked).ok());
        REQUIRE((*fresh)->tracker()->track(second, points, guesses, tracked).ok());
        return tracked;
    };
    const kuupvo::vo::TrackedPoints full = follow({});
    const auto found_full = std::count(full.found.begin(), full.found.end(), 1);
    REQUIRE(found_full > 0.6 * static_cast<double>(points.size()));

    // Guessed at the answer: the short search finds the same points at the same pixels.
    std::vector<cv::Point2f> guesses = full.points;
    const kuupvo::vo::TrackedPoints good = follow(guesses);
    int same = 0;
    for (std::size_t i = 0; i < points.size(); ++i)
        if (full.found[i] && good.found[i] && cv::norm(good.points[i] - full.points[i]) < 0.1) ++same;
    CHECK(same > 0.97 * static_cast<double>(found_full));

    // Guessed 40 px off, or not at all (non-finite): the full search from the start takes over.
    for (cv::Point2f& g : guesses) g += cv::Point2f(40, 0);
    guesses[0] = cv::Point2f(std::numeric_limits<float>::quiet_NaN(), 0);
    const kuupvo::vo::TrackedPoints wrong = follow(guesses);
    const auto found_wrong = std::count(wrong.found.begin(), wrong.found.end(), 1);
    CHECK(found_wrong > 0.97 * static_cast<double>(found_full));
    CHECK(wrong.found[0] == full.found[0]);

    // One guess per point, or none.
    auto fresh = kuupvo::vo::create_front_end(config);
    REQUIRE(fresh.ok());
    kuupvo::vo::TrackedPoints tracked;
    REQUIRE((*fresh)->tracker()->track(first, {}, {}, tracked).ok());
    const auto r = (*fresh)->tracker()->track(second, points, {points[0]}, tracked);
    CHECK(!r.ok());
    CHECK(r.message() == "klt: 1 guesses for " + std::to_string(points.size()) + " points");
}

TEST_CASE("features: bad input is an error naming the front-end") {
    auto front_end = kuupvo::vo::create_front_end(config_for(FrontEndType::orb));
    REQUIRE(front_end.ok());
    Features features;
    auto r = (*front_end)->detect(cv::Mat(), cv::Mat(), features);
    REQUIRE_FALSE(r.ok());
    CHECK(r.message() == "orb: the image is empty");
    r = (*front_end)->detect(cv::Mat(40, 40, CV_8UC3, cv::Scalar::all(0)), cv::Mat(), features);
    REQUIRE_FALSE(r.ok());
    CHECK(r.message().find("orb: expected a grey 8-bit image (CV_8UC1)") == 0);
    r = (*front_end)->detect(cv::Mat(40, 40, CV_8UC1, cv::Scalar(0)), cv::Mat(20, 20, CV_8UC1), features);
    REQUIRE_FALSE(r.ok());
    CHECK(r.message().find("orb: the mask must be CV_8UC1 of the image's size 40x40") == 0);

    auto klt = kuupvo::vo::create_front_end(config_for(FrontEndType::klt));
    REQUIRE(klt.ok());
    kuupvo::vo::TrackedPoints tracked;
    auto* tracker = (*klt)->tracker();
    REQUIRE(tracker->track(cv::Mat(40, 40, CV_8UC1, cv::Scalar(0)), {{1, 1}}, {}, tracked).ok());
    r = tracker->track(cv::Mat(30, 40, CV_8UC1, cv::Scalar(0)), {{1, 1}}, {}, tracked);
    REQUIRE_FALSE(r.ok());
    CHECK(r.message() == "klt: the image is 40x30, the one before 40x40");
    // The new size is kept: the next image of that size is tracked again.
    CHECK(tracker->track(cv::Mat(30, 40, CV_8UC1, cv::Scalar(0)), {{1, 1}}, {}, tracked).ok());
    r = tracker->track(cv::Mat(), {{1, 1}}, {}, tracked);
    REQUIRE_FALSE(r.ok());
    CHECK(r.message() == "klt: the image is empty");
}

TEST_CASE("features: surf and cuda_orb say why this build lacks them") {
    auto surf = kuupvo::vo::create_front_end(config_for(FrontEndType::surf));
    auto cuda = kuupvo::vo::create_front_end(config_for(FrontEndType::cuda_orb));
#if KUUPVO_HAVE_XFEATURES2D
    MESSAGE("this OpenCV has xfeatures2d: surf ", surf.ok() ? "works" : surf.message());
#else
    REQUIRE_FALSE(surf.ok());
    CHECK(surf.message().find("vo.features.type: surf needs OpenCV's xfeatures2d module with the nonfree "
                              "algorithms, which this build's OpenCV (" KUUPVO_OPENCV_VERSION ") lacks") == 0);
    CHECK(surf.message().find("OPENCV_ENABLE_NONFREE=ON") != std::string::npos);
#endif
#if KUUPVO_HAVE_OPENCV_CUDA
    MESSAGE("this OpenCV has CUDA: cuda_orb ", cuda.ok() ? "works" : cuda.message());
#else
    REQUIRE_FALSE(cuda.ok());
    CHECK(cuda.message().find("vo.features.type: cuda_orb needs OpenCV's CUDA modules") == 0);
#endif
}

TEST_CASE("features: the config is read strictly") {
    auto r = kuupvo::config::read(nlohmann::json::parse(R"({"type": "freak", "grid": {"cols": 0}})"), FeaturesConfig{},
                                  "vo.features");
    REQUIRE_FALSE(r.ok());
    CHECK(r.message().find("vo.features.type: 'freak' is not one of: orb, sift, akaze, brisk, klt, surf, cuda_orb") !=
          std::string::npos);
    CHECK(r.message().find("vo.features.grid.cols: 0 is not in [1, 64]") != std::string::npos);
    auto even =
        kuupvo::config::read(nlohmann::json::parse(R"({"klt": {"window_px": 20}})"), FeaturesConfig{}, "vo.features");
    REQUIRE_FALSE(even.ok());
    CHECK(even.message() == "vo.features.klt.window_px: must be odd");
    auto ok = kuupvo::config::read(nlohmann::json::parse(R"({"type": "klt", "klt": {"corners": "shi_tomasi"}})"),
                                   FeaturesConfig{}, "vo.features");
    REQUIRE(ok.ok());
    CHECK(ok->type == FrontEndType::klt);
    CHECK(ok->klt.corners == kuupvo::vo::CornerType::shi_tomasi);
}
