#include <doctest/doctest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include "daemon/annotation_sinks.hpp"
#include "test/support/data.hpp"

namespace vo = kuupvo::vo;
using kuupvo::daemon::annotated_replay_sink;

TEST_CASE("preview message: a JPEG in bot_core.image_t that decodes to the annotated frame's size") {
    cv::Mat annotated(180, 320, CV_8UC3, cv::Scalar(0, 128, 255));
    const auto message = kuupvo::daemon::preview_message(annotated, kuupvo::Timestamp::from_ns(1'500'000'000), 80);
    REQUIRE(message.ok());
    CHECK(message->utime == 1'500'000);
    CHECK(message->width == 320);
    CHECK(message->height == 180);
    CHECK(message->row_stride == 960);
    CHECK(message->pixelformat == bot_core::image_t::PIXEL_FORMAT_MJPEG);
    CHECK(message->size == static_cast<int>(message->data.size()));
    CHECK(message->nmetadata == 0);
    const cv::Mat decoded = cv::imdecode(message->data, cv::IMREAD_COLOR);
    REQUIRE_FALSE(decoded.empty());
    CHECK(decoded.size() == annotated.size());
    const cv::Vec3b centre = decoded.at<cv::Vec3b>(90, 160);
    CHECK(std::abs(centre[1] - 128) <= 3);
    CHECK(centre[2] >= 250);
}

TEST_CASE("annotated replay: a PNG per frame named by its sequence, in a new or empty folder only") {
    kuupvo::test::TempDir dir;
    const std::string folder = dir.file("annotated");
    auto sink = annotated_replay_sink(folder, 20);
    REQUIRE(sink.ok());
    vo::Odometry odometry;
    odometry.sequence = 42;
    REQUIRE((*sink)(odometry, cv::Mat(30, 64, CV_8UC3, cv::Scalar(7, 7, 7))).ok());
    const cv::Mat written = cv::imread(folder + "/frame_000042.png");
    CHECK(written.cols == 64);
    CHECK(written.rows == 30);

    const auto again = annotated_replay_sink(folder, 20);
    REQUIRE_FALSE(again.ok());
    CHECK(again.message() ==
          "--annotated-video: the folder " + folder + " is not empty (its frames would mix with this run's)");
    kuupvo::test::write_file(dir.file("file"), "x");
    CHECK_FALSE(annotated_replay_sink(dir.file("file"), 20).ok());
    const auto no_folder = annotated_replay_sink(dir.file("missing/out.mp4"), 20);
    REQUIRE_FALSE(no_folder.ok());
    CHECK(no_folder.message() == "--annotated-video: the folder " + dir.file("missing") + " of " +
                                     dir.file("missing/out.mp4") + " does not exist");
}

TEST_CASE("annotated replay: a video holds every frame written to it") {
    kuupvo::test::TempDir dir;
    const std::string file = dir.file("annotated.avi");
    {
        auto sink = annotated_replay_sink(file, 10);
        REQUIRE(sink.ok());
        vo::Odometry odometry;
        for (int i = 0; i < 5; ++i) REQUIRE((*sink)(odometry, cv::Mat(96, 128, CV_8UC3, cv::Scalar(i * 40))).ok());
    }
    cv::VideoCapture video(file);
    REQUIRE(video.isOpened());
    int frames = 0;
    for (cv::Mat image; video.read(image);) {
        CHECK(image.cols == 128);
        ++frames;
    }
    CHECK(frames == 5);
}
