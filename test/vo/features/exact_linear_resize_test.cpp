#include <doctest/doctest.h>

#include <cmath>
#include <utility>
#include <vector>

#include <opencv2/imgproc.hpp>

#include "vo/features/exact_linear_resize.hpp"

using kuupvo::vo::ExactLinearResize;

TEST_CASE("exact linear resize: ORB's pyramids and other sizes, to the bit as cv::resize with INTER_LINEAR_EXACT") {
    // Each level of the pyramids of KITTI's 1226x370 and the IMX219's 1280x720 from the one before, at ORB's 1.2; an
    // image shrunk to a single pixel, enlarged, and moved by one pixel per axis.
    std::vector<std::pair<cv::Size, cv::Size>> pairs;
    for (const cv::Size image : {cv::Size(1226, 370), cv::Size(1280, 720)}) {
        cv::Size before = image;
        for (int level = 1; level < 8; ++level) {
            const auto scale = static_cast<float>(std::pow(1.2, level));
            const cv::Size size(cvRound(static_cast<float>(image.width) / scale),
                                cvRound(static_cast<float>(image.height) / scale));
            pairs.emplace_back(before, size);
            before = size;
        }
    }
    pairs.emplace_back(cv::Size(2, 2), cv::Size(1, 1));
    pairs.emplace_back(cv::Size(100, 50), cv::Size(150, 80));
    pairs.emplace_back(cv::Size(37, 91), cv::Size(36, 90));
    ExactLinearResize resize;
    cv::RNG rng(11);
    for (const auto& [from, to] : pairs) {
        CAPTURE(from);
        CAPTURE(to);
        cv::Mat image(from, CV_8UC1), by_opencv, here;
        rng.fill(image, cv::RNG::UNIFORM, 0, 256);
        cv::resize(image, by_opencv, to, 0, 0, cv::INTER_LINEAR_EXACT);
        CHECK(resize.runs_here(from, to));
        resize.resize(image, here, to);
        REQUIRE(here.size() == to);
        CHECK(cv::norm(by_opencv, here, cv::NORM_INF) == 0);
    }
    // Colour goes to cv::resize.
    cv::Mat colour(40, 60, CV_8UC3), by_opencv, here;
    rng.fill(colour, cv::RNG::UNIFORM, 0, 256);
    cv::resize(colour, by_opencv, cv::Size(50, 33), 0, 0, cv::INTER_LINEAR_EXACT);
    resize.resize(colour, here, cv::Size(50, 33));
    CHECK(cv::norm(by_opencv, here, cv::NORM_INF) == 0);
}
