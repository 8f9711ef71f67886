// The V4L2 source without a camera (a missing path, a file that is no V4L2 device) and, where this machine has
// one, against a real /dev/video0 (skipped visibly otherwise). The cases named "v4l2 vivid: ..." run against the
// kernel's vivid test driver at $KUUPVO_TEST_VIVID (the system test's VM loads it; skipped elsewhere).
#include <doctest/doctest.h>

#include <cstdlib>
#include <filesystem>
#include <vector>

#include <opencv2/core.hpp>

#include "capture/live/open_live_source.hpp"
#include "capture/v4l2/v4l2_camera.hpp"
#include "common/log.hpp"

using namespace kuupvo;
using namespace kuupvo::capture;

namespace {

CaptureConfig v4l2_config(const std::string& device) {
    CaptureConfig config;
    config.kind = CaptureKind::v4l2;
    config.device = device;
    config.poll_timeout_ms = 10;
    return config;
}

/// The vivid capture node to test against, from $KUUPVO_TEST_VIVID; empty when unset.
std::string vivid_device() {
    const char* device = std::getenv("KUUPVO_TEST_VIVID");
    return device ? device : "";
}

/// Opens a session with `config` and returns its third frame (the first ones of a fresh stream may be partial),
/// or the open's error.
Result<Frame> third_frame(const CaptureConfig& config) {
    auto session = open_v4l2_session(config);
    if (!session) return session.error();
    Frame frame;
    FrameSourceCounters counters;
    int frames = 0;
    for (int wait = 0; wait < 100 && frames < 3; ++wait) {
        auto got = (*session)->wait_frame(200, frame, counters);
        if (!got) return got.error();
        frames += *got ? 1 : 0;
    }
    if (frames < 3) return make_error(log::str(config.device, ": ", frames, " frames in 20 s"));
    return frame;
}

bool have_video_device() {
    std::error_code ec;
    return std::filesystem::exists("/dev/video0", ec);
}

}  // namespace

TEST_CASE("v4l2: a missing device path is an error naming it") {
    auto session = open_v4l2_session(v4l2_config("/dev/kuupvo-no-such-video"));
    REQUIRE_FALSE(session.ok());
    CHECK(session.message() == "/dev/kuupvo-no-such-video: cannot open: No such file or directory");
}

TEST_CASE("v4l2: a file that is no V4L2 device is an error naming it") {
    auto session = open_v4l2_session(v4l2_config("/dev/null"));
    REQUIRE_FALSE(session.ok());
    CHECK(session.message().rfind("/dev/null: not a V4L2 device (VIDIOC_QUERYCAP): ", 0) == 0);
}

TEST_CASE("v4l2: the source keeps running while the device is missing and says why") {
    auto source = open_live_source(v4l2_config("/dev/kuupvo-no-such-video"));
    REQUIRE_MESSAGE(source.ok(), source.message());
    CHECK((*source)->name() == "v4l2:/dev/kuupvo-no-such-video");
    Frame frame;
    for (int i = 0; i < 3; ++i) {
        auto next = (*source)->next(frame);
        REQUIRE(next.ok());
        CHECK(*next == NextFrame::no_frame_yet);
    }
    const CameraLinkStatus status = (*source)->link_status();
    CHECK(status.link == CameraLink::waiting);
    CHECK(status.detail == "/dev/kuupvo-no-such-video: cannot open: No such file or directory");
    CHECK((*source)->counters().frames_delivered == 0);
}

TEST_CASE("v4l2: capture.kind replay is no live source") {
    CaptureConfig config;
    config.kind = CaptureKind::replay;
    auto source = open_live_source(config);
    REQUIRE_FALSE(source.ok());
    CHECK(source.message() == "capture.kind replay: not a live camera (a dataset is opened with the replay block)");
}

TEST_CASE("v4l2: frames from /dev/video0 are grey, in order, on CLOCK_MONOTONIC" *
          doctest::skip(!have_video_device())) {
    // Whatever the device offers: GREY is asked for, and the driver may answer with another format kuupvo converts.
    CaptureConfig config = v4l2_config("/dev/video0");
    config.pixel_format = PixelFormat::grey;
    config.width = 640;
    config.height = 480;
    config.poll_timeout_ms = 500;
    auto source = open_live_source(config);
    REQUIRE(source.ok());
    Frame frame;
    Timestamp previous;
    int frames = 0;
    for (int call = 0; call < 40 && frames < 3; ++call) {
        auto next = (*source)->next(frame);
        REQUIRE_MESSAGE(next.ok(), next.message());
        if (*next == NextFrame::no_frame_yet) continue;
        CHECK(*next == NextFrame::frame);
        CHECK(frame.image.type() == CV_8UC1);
        CHECK(frame.capture_time > previous);
        CHECK(std::abs(seconds_between(monotonic_clock().now(), frame.capture_time)) < 5.0);
        previous = frame.capture_time;
        ++frames;
    }
    CHECK_MESSAGE(frames == 3, "link: ", (*source)->link_status().detail);
}

TEST_CASE("v4l2 vivid: every format vivid offers that kuupvo converts gives the same grey test pattern" *
          doctest::skip(vivid_device().empty())) {
    CaptureConfig config = v4l2_config(vivid_device());
    config.width = 640;
    config.height = 360;
    config.pixel_format = PixelFormat::grey;
    auto reference = third_frame(config);
    REQUIRE_MESSAGE(reference.ok(), reference.message());
    REQUIRE(reference->image.type() == CV_8UC1);
    cv::Scalar reference_mean, reference_std;
    cv::meanStdDev(reference->image, reference_mean, reference_std);
    CHECK(reference_std[0] > 20.0);  // colour bars, not a flat image
    // vivid's luma is the same pattern in every format; chroma subsampling and demosaicing move the mean a little.
    for (const PixelFormat format : {PixelFormat::yuyv, PixelFormat::uyvy, PixelFormat::nv12, PixelFormat::yuv420,
                                     PixelFormat::y16, PixelFormat::rggb8, PixelFormat::rg10}) {
        const std::string name(config::name_of(format, kPixelFormatNames));
        CAPTURE(name);
        config.pixel_format = format;
        auto frame = third_frame(config);
        REQUIRE_MESSAGE(frame.ok(), frame.message());
        CHECK(frame->image.type() == CV_8UC1);
        CHECK(frame->image.cols == 640);
        CHECK(frame->image.rows == 360);
        cv::Scalar mean, stddev;
        cv::meanStdDev(frame->image, mean, stddev);
        MESSAGE(name, ": mean ", mean[0], " (GREY ", reference_mean[0], "), stddev ", stddev[0], " (GREY ",
                reference_std[0], ")");
        CHECK(std::abs(mean[0] - reference_mean[0]) < 25.0);
        CHECK(stddev[0] > 0.5 * reference_std[0]);
    }
}

TEST_CASE("v4l2 vivid: the resolution changes with the config; a size the device lacks is refused naming both" *
          doctest::skip(vivid_device().empty())) {
    CaptureConfig config = v4l2_config(vivid_device());
    config.pixel_format = PixelFormat::yuyv;
    for (const auto& [width, height] : std::vector<std::pair<int, int>>{{320, 180}, {1280, 720}, {640, 480}}) {
        config.width = width;
        config.height = height;
        auto frame = third_frame(config);
        REQUIRE_MESSAGE(frame.ok(), frame.message());
        CHECK(frame->image.cols == width);
        CHECK(frame->image.rows == height);
        CHECK(std::abs(seconds_between(monotonic_clock().now(), frame->capture_time)) < 5.0);  // CLOCK_MONOTONIC stamps
    }
    config.width = 1000;
    config.height = 600;
    auto refused = open_v4l2_session(config);
    REQUIRE_FALSE(refused.ok());
    CHECK_MESSAGE(refused.message().rfind(vivid_device() + ": asked for 1000x600, the device gives ", 0) == 0,
                  refused.message());
}
