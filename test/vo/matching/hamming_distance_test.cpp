#include <doctest/doctest.h>

#include <opencv2/features2d.hpp>

#include "vo/matching/descriptor_matcher.hpp"
#include "vo/matching/hamming_distance.hpp"

using kuupvo::vo::DescriptorMatcher;
using kuupvo::vo::Features;
using kuupvo::vo::MatchFilter;
using kuupvo::vo::MatchingConfig;

namespace {

/// Binary features of `bytes` bytes with only `varied_bits` random bits each (the rest zero), so that many
/// distances tie.
Features random_features(int count, int bytes, int varied_bits, std::uint64_t seed) {
    cv::RNG rng(seed);
    Features f;
    f.binary = true;
    f.descriptors = cv::Mat::zeros(count, bytes, CV_8U);
    for (int r = 0; r < count; ++r) {
        for (int b = 0; b < varied_bits; ++b) {
            const int bit = static_cast<int>(rng.uniform(0, bytes * 8));
            f.descriptors.at<std::uint8_t>(r, bit / 8) ^= static_cast<std::uint8_t>(1u << (bit % 8));
        }
        f.keypoints.emplace_back(cv::Point2f(static_cast<float>(r), 0.f), 1.f);
    }
    return f;
}

/// OpenCV's brute force with the same filter, as DescriptorMatcher used before it had its own.
std::vector<cv::DMatch> opencv_matches(const MatchingConfig& config, const Features& q, const Features& t) {
    cv::BFMatcher matcher(cv::NORM_HAMMING);
    std::vector<std::vector<cv::DMatch>> forward, backward;
    std::vector<cv::DMatch> out;
    if (config.filter == MatchFilter::ratio_test) {
        matcher.knnMatch(q.descriptors, t.descriptors, forward, 2);
        for (const auto& n : forward)
            if (n.size() == 1 || n[0].distance < config.ratio * n[1].distance) out.push_back(n[0]);
    } else {
        matcher.knnMatch(q.descriptors, t.descriptors, forward, 1);
        matcher.knnMatch(t.descriptors, q.descriptors, backward, 1);
        for (const auto& n : forward)
            if (backward[static_cast<std::size_t>(n[0].trainIdx)][0].trainIdx == n[0].queryIdx) out.push_back(n[0]);
    }
    kuupvo::vo::keep_one_match_per_train(out);
    return out;
}

}  // namespace

TEST_CASE("hamming distance: equals OpenCV's for every descriptor length, tails included") {
    for (int bytes : {1, 7, 8, 32, 61, 64}) {
        const Features a = random_features(20, bytes, bytes * 4, 1), b = random_features(20, bytes, bytes * 4, 2);
        for (int i = 0; i < 20; ++i)
            CHECK(kuupvo::vo::hamming_distance(a.descriptors.ptr<std::uint8_t>(i), b.descriptors.ptr<std::uint8_t>(i),
                                               bytes) ==
                  static_cast<int>(cv::norm(a.descriptors.row(i), b.descriptors.row(i), cv::NORM_HAMMING)));
    }
}

TEST_CASE("hamming brute force: the same matches as OpenCV's BFMatcher, ties included, for both filters") {
    for (int bytes : {32, 61, 64}) {
        for (MatchFilter filter : {MatchFilter::ratio_test, MatchFilter::cross_check}) {
            CAPTURE(bytes);
            CAPTURE(static_cast<int>(filter));
            MatchingConfig config;
            config.filter = filter;
            // The train rows are query rows with a few bits flipped, every fourth one a copy of the row before
            // it, so that nearest neighbours tie exactly; few varied bits make near ties common too.
            const Features q = random_features(300, bytes, 12, 3);
            Features t = random_features(280, bytes, 3, 4);
            for (int r = 0; r < t.descriptors.rows; ++r) {
                if (r % 4 == 3) {
                    t.descriptors.row(r - 1).copyTo(t.descriptors.row(r));
                } else {
                    cv::bitwise_xor(t.descriptors.row(r), q.descriptors.row(r), t.descriptors.row(r));
                }
            }
            auto matcher = DescriptorMatcher::create(config);
            REQUIRE(matcher.ok());
            std::vector<cv::DMatch> ours;
            REQUIRE(matcher->match(q, t, ours).ok());
            const std::vector<cv::DMatch> reference = opencv_matches(config, q, t);
            REQUIRE(ours.size() == reference.size());
            CHECK(ours.size() > 20);
            for (std::size_t k = 0; k < ours.size(); ++k) {
                CHECK(ours[k].queryIdx == reference[k].queryIdx);
                CHECK(ours[k].trainIdx == reference[k].trainIdx);
                CHECK(ours[k].distance == reference[k].distance);
            }
        }
    }
}

TEST_CASE("hamming brute force: every kernel this CPU runs gives the portable loop's neighbours, ties included") {
    using kuupvo::vo::HammingKernel;
    using kuupvo::vo::TwoNearest;
    const auto kernels = kuupvo::vo::hamming_kernels_available();
    REQUIRE(!kernels.empty());
    CHECK(kernels.back() == HammingKernel::portable);
#if defined(__aarch64__)
    // The rover's CPU: every aarch64 CPU has NEON, so that is the kernel hamming_nearest takes there.
    CHECK(kernels.front() == HammingKernel::neon);
#endif
    MESSAGE("hamming kernels on this CPU: ", kernels.size(), " (the vector ones that are missing go untested here)");
    // ORB's 32 bytes (the vector kernels' case) and one other length; train sets of every size around a block of
    // eight rows and of four (the NEON kernel's groups), with exact ties (every third row a copy of the one before)
    // and near ties (few varied bits).
    for (const int bytes : {32, 61}) {
        for (const int train_rows : {0, 1, 3, 4, 5, 7, 8, 9, 16, 283}) {
            CAPTURE(bytes);
            CAPTURE(train_rows);
            const Features q = random_features(150, bytes, 10, 5);
            Features t = random_features(train_rows, bytes, 3, 6);
            for (int r = 0; r < train_rows; ++r) {
                if (r % 3 == 2) {
                    t.descriptors.row(r - 1).copyTo(t.descriptors.row(r));
                } else {
                    cv::bitwise_xor(t.descriptors.row(r), q.descriptors.row(r % 150), t.descriptors.row(r));
                }
            }
            std::vector<TwoNearest> portable;
            kuupvo::vo::hamming_nearest(q.descriptors, t.descriptors, portable, nullptr, HammingKernel::portable);
            for (const HammingKernel kernel : kernels) {
                CAPTURE(static_cast<int>(kernel));
                std::vector<TwoNearest> nearest;
                kuupvo::vo::hamming_nearest(q.descriptors, t.descriptors, nearest, nullptr, kernel);
                REQUIRE(nearest.size() == portable.size());
                for (std::size_t i = 0; i < nearest.size(); ++i) {
                    CHECK(nearest[i].index == portable[i].index);
                    CHECK(nearest[i].distance == portable[i].distance);
                    CHECK(nearest[i].second_distance == portable[i].second_distance);
                }
            }
        }
    }
}
