#include <doctest/doctest.h>

#include <cstdlib>

#include <opencv2/core.hpp>

#include "vo/annotation/annotated_frame.hpp"

namespace vo = kuupvo::vo;

namespace {

/// A 320x240 mid-grey frame with an inlier at (100, 80) that moved 10 px right and an outlier at (250, 200).
vo::Odometry tracked_frame() {
    vo::Odometry odometry;
    odometry.sequence = 42;
    odometry.state = vo::TrackingState::tracking;
    odometry.has_pose = true;
    odometry.features = 150;
    odometry.inliers = 97;
    odometry.reset_counter = 3;
    odometry.times[vo::Stage::total] = 12.25;
    odometry.view.image = cv::Mat(240, 320, CV_8UC1, cv::Scalar(128));
    odometry.view.points.push_back({100, 80, 10, 0, vo::PointStatus::inlier});
    odometry.view.points.push_back({250, 200, 0, 0, vo::PointStatus::outlier});
    return odometry;
}

cv::Vec3b colour_of(vo::PointStatus status) {
    const auto& c = vo::kPointStatusColours[static_cast<std::size_t>(status)];
    return {c[0], c[1], c[2]};
}

/// Within antialiasing's blending of the colour (every channel within 40 of it).
bool near(const cv::Vec3b& pixel, const cv::Vec3b& colour) {
    for (int c = 0; c < 3; ++c)
        if (std::abs(pixel[c] - colour[c]) > 40) return false;
    return true;
}

}  // namespace

TEST_CASE("an inlier is drawn filled in its colour at its pixel, scaled to the requested width") {
    const auto annotated = vo::annotate_frame(tracked_frame(), 640);
    REQUIRE(annotated.ok());
    const cv::Mat& image = *annotated;
    CHECK(image.cols == 640);
    CHECK(image.type() == CV_8UC3);
    CHECK(image.rows > 480);  // the image at twice its size, and the text strip below it
    // Twice the size: the inlier sits at (200, 160), a filled disc.
    CHECK(image.at<cv::Vec3b>(160, 200) == colour_of(vo::PointStatus::inlier));
    // Its flow line runs back 20 px to the left, where it came from.
    CHECK(near(image.at<cv::Vec3b>(160, 188), colour_of(vo::PointStatus::inlier)));
    // The outlier is a ring: its rim is red, its centre keeps the frame's grey.
    const cv::Vec3b outlier_centre = image.at<cv::Vec3b>(400, 500);
    CHECK(near(outlier_centre, cv::Vec3b(128, 128, 128)));
    bool red_rim = false;
    for (int dx = -8; dx <= 8; ++dx)
        red_rim |= near(image.at<cv::Vec3b>(400, 500 + dx), colour_of(vo::PointStatus::outlier));
    CHECK(red_rim);
    // Away from any point the frame is its grey, turned to colour.
    CHECK(image.at<cv::Vec3b>(20, 20) == cv::Vec3b(128, 128, 128));
}

TEST_CASE("the text strip carries the state, inliers over features, the keyframe rule, resets and the time") {
    vo::Odometry odometry = tracked_frame();
    auto text = vo::annotation_text(odometry);
    CHECK(text[0] == "#42  tracking  inliers 97 / 150  keyframe none  resets 3");
    CHECK(text[1] == "scale unknown  slip unknown  12.2 ms");

    odometry.state = vo::TrackingState::lost;
    odometry.keyframe = true;
    odometry.keyframe_rule = vo::KeyframeRule::match_ratio;
    vo::MetricOdometry metric;
    metric.source = vo::ScaleSource::camera_height;
    metric.metres_per_unit = 0.512;
    metric.relative_sigma = 0.034;
    metric.slip.known = true;
    metric.slip.ratio = 0.41;
    metric.slip.slipping = true;
    odometry.metric = metric;
    text = vo::annotation_text(odometry);
    CHECK(text[0] == "#42  lost  inliers 97 / 150  keyframe " +
                         std::string(vo::rule_name(vo::KeyframeRule::match_ratio)) + "  resets 3");
    CHECK(text[1] == "scale 0.512 m/unit +-3.4% (" +
                         std::string(vo::scale_source_name(vo::ScaleSource::camera_height)) +
                         ")  slip 41% SLIPPING  12.2 ms");

    // The strip is drawn: its rows hold light text pixels on the dark background.
    const auto annotated = vo::annotate_frame(odometry, 640);
    REQUIRE(annotated.ok());
    const cv::Mat strip = annotated->rowRange(480, annotated->rows);
    cv::Mat grey;
    cv::extractChannel(strip, grey, 1);
    CHECK(cv::countNonZero(grey > 150) > 200);
}

TEST_CASE("without the pipeline's view the fallback frame is drawn, and bad requests are errors") {
    vo::Odometry odometry = tracked_frame();
    odometry.view = {};
    CHECK_FALSE(vo::annotate_frame(odometry, 640).ok());
    const cv::Mat camera(120, 160, CV_8UC3, cv::Scalar(10, 20, 30));
    const auto annotated = vo::annotate_frame(odometry, 320, camera);
    REQUIRE(annotated.ok());
    CHECK(annotated->cols == 320);
    CHECK(annotated->at<cv::Vec3b>(100, 100) == cv::Vec3b(10, 20, 30));

    const auto narrow = vo::annotate_frame(tracked_frame(), 10);
    REQUIRE_FALSE(narrow.ok());
    CHECK(narrow.message() == "annotated frame: width 10 px is not in [64, 8192]");
    odometry.view.image = cv::Mat(10, 10, CV_16UC1);
    CHECK_FALSE(vo::annotate_frame(odometry, 640).ok());
}
