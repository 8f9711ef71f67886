// The recovery of live sources, driven by a fake clock and scripted camera sessions standing in for the hardware
// (the real V4L2 session is tested against a device where one exists): a camera missing at start, one that fails
// mid-run, one that stops delivering, and the first frame after a loss reported for the firewall reset.
#include <doctest/doctest.h>

#include <deque>
#include <memory>
#include <string>

#include "capture/live/reconnecting_source.hpp"

using namespace kuupvo;
using namespace kuupvo::capture;

namespace {

/// One scripted wait_frame() outcome: a frame (with `dropped` frames the device lost before it), a timeout, or
/// an error.
struct Event {
    enum class Kind { frame, timeout, error } kind;
    std::uint64_t dropped = 0;
    std::string error;
};
Event frame_event(std::uint64_t dropped = 0) { return {Event::Kind::frame, dropped, {}}; }
Event timeout_event() { return {Event::Kind::timeout, 0, {}}; }
Event error_event(std::string message) { return {Event::Kind::error, 0, std::move(message)}; }

class ScriptedSession final : public CameraSession {
public:
    ScriptedSession(std::deque<Event> events, FakeClock& clock, int& open_sessions)
        : events_(std::move(events)), clock_(clock), open_sessions_(open_sessions) {
        ++open_sessions_;
    }
    ~ScriptedSession() override { --open_sessions_; }

    Result<bool> wait_frame(int timeout_ms, Frame& frame, FrameSourceCounters& counters) override {
        const Event event = events_.empty() ? timeout_event() : events_.front();
        if (!events_.empty()) events_.pop_front();
        switch (event.kind) {
            case Event::Kind::timeout: clock_.sleep_for(timeout_ms * 1e-3); return false;
            case Event::Kind::error: return make_error(event.error);
            case Event::Kind::frame: break;
        }
        clock_.sleep_for(0.05);
        counters.frames_dropped += event.dropped;
        frame.image = cv::Mat(4, 4, CV_8UC1, cv::Scalar(7));
        frame.capture_time = clock_.now();
        return true;
    }

private:
    std::deque<Event> events_;
    FakeClock& clock_;
    int& open_sessions_;
};

/// Answers each open with the next scripted outcome: an error message, or a session playing its events.
struct ScriptedCamera {
    struct Opening {
        std::string error;  ///< empty: the open succeeds
        std::deque<Event> events;
    };
    std::deque<Opening> openings;
    FakeClock clock;
    int opens = 0;
    int open_sessions = 0;

    SessionOpener opener() {
        return [this]() -> Result<std::unique_ptr<CameraSession>> {
            ++opens;
            REQUIRE_FALSE(openings.empty());
            Opening opening = openings.front();
            openings.pop_front();
            if (!opening.error.empty()) return make_error(opening.error);
            return std::unique_ptr<CameraSession>(
                std::make_unique<ScriptedSession>(std::move(opening.events), clock, open_sessions));
        };
    }
};

CaptureConfig test_config() {
    CaptureConfig config;
    config.kind = CaptureKind::v4l2;
    config.poll_timeout_ms = 200;
    config.stall_timeout_s = 1.0;
    config.retry = RetryBackoffConfig{0.5, 10.0};
    return config;
}

/// Calls next() until it gives something other than no_frame_yet (at most `limit` times).
NextFrame next_delivery(FrameSource& source, Frame& frame, int limit = 1000) {
    for (int i = 0; i < limit; ++i) {
        auto next = source.next(frame);
        REQUIRE_MESSAGE(next.ok(), next.message());
        if (*next != NextFrame::no_frame_yet) return *next;
    }
    FAIL("no frame after ", limit, " calls");
    return NextFrame::no_frame_yet;
}

}  // namespace

TEST_CASE("reconnecting source: a camera missing at start is retried with backoff until it appears") {
    ScriptedCamera camera;
    const std::string missing = "/dev/video0: cannot open: No such file or directory";
    camera.openings = {{missing, {}}, {missing, {}}, {"", {frame_event()}}};
    ReconnectingSource source("v4l2:/dev/video0", test_config(), camera.opener(), camera.clock);
    CHECK(source.link_status().link == CameraLink::waiting);
    CHECK(source.nominal_fps() == doctest::Approx(test_config().fps));  // the rate asked of the camera

    Frame frame;
    auto first = source.next(frame);
    REQUIRE(first.ok());
    CHECK(*first == NextFrame::no_frame_yet);
    CHECK(source.link_status().link == CameraLink::waiting);
    CHECK(source.link_status().detail == missing);
    CHECK(camera.opens == 1);

    // Waits 0.5 s then 1 s between the attempts, each next() sleeping at most the poll timeout.
    CHECK(next_delivery(source, frame) == NextFrame::frame);  // the first start is no reconnection
    CHECK(camera.opens == 3);
    CHECK(camera.clock.now().seconds() == doctest::Approx(1.55));
    CHECK(source.link_status().link == CameraLink::streaming);
    CHECK(source.link_status().detail.empty());
    CHECK(frame.source == "v4l2:/dev/video0");
    CHECK(frame.sequence == 0);
    CHECK(source.counters().reconnects == 0);
}

TEST_CASE("reconnecting source: an error mid-run closes the camera, retries, and flags the first frame back") {
    ScriptedCamera camera;
    const std::string gone = "/dev/video0: VIDIOC_DQBUF failed: No such device";
    camera.openings = {{"", {frame_event(), frame_event(2), error_event(gone)}},
                       {"/dev/video0: cannot open: No such file or directory", {}},
                       {"", {frame_event()}}};
    ReconnectingSource source("v4l2:/dev/video0", test_config(), camera.opener(), camera.clock);

    Frame frame;
    CHECK(next_delivery(source, frame) == NextFrame::frame);
    CHECK(frame.sequence == 0);
    CHECK(next_delivery(source, frame) == NextFrame::frame);
    CHECK(frame.sequence == 3);  // the two frames the device dropped are counted in the sequence
    CHECK(source.counters().frames_dropped == 2);

    auto lost = source.next(frame);
    REQUIRE(lost.ok());
    CHECK(*lost == NextFrame::no_frame_yet);
    CHECK(source.link_status().link == CameraLink::lost);
    CHECK(source.link_status().detail == gone);
    CHECK(camera.open_sessions == 0);  // the broken session was closed at once

    const double lost_at = camera.clock.now().seconds();
    CHECK(next_delivery(source, frame) == NextFrame::frame_after_reconnect);
    CHECK(camera.clock.now().seconds() - lost_at ==
          doctest::Approx(0.5 + 1.0 + 0.05));  // waits restart at the initial one
    CHECK(source.link_status().link == CameraLink::streaming);
    CHECK(source.counters().reconnects == 1);
    CHECK(source.counters().frames_delivered == 3);
    CHECK(frame.sequence == 4);
}

TEST_CASE("reconnecting source: a camera that stops delivering counts as lost after the stall timeout") {
    ScriptedCamera camera;
    camera.openings = {{"", {frame_event()}},  // then only timeouts
                       {"", {frame_event()}}};
    ReconnectingSource source("v4l2:/dev/video0", test_config(), camera.opener(), camera.clock);

    Frame frame;
    CHECK(next_delivery(source, frame) == NextFrame::frame);
    const double last_frame_at = camera.clock.now().seconds();
    int timeouts = 0;
    while (source.link_status().link == CameraLink::streaming && timeouts < 100) {
        auto next = source.next(frame);
        REQUIRE(next.ok());
        CHECK(*next == NextFrame::no_frame_yet);
        ++timeouts;
    }
    CHECK(timeouts == 6);  // 6 waits of 0.2 s pass the 1 s stall timeout
    CHECK(camera.clock.now().seconds() - last_frame_at == doctest::Approx(1.2));
    CHECK(source.link_status().link == CameraLink::lost);
    CHECK(source.link_status().detail == "no frame for 1 s");
    CHECK(camera.open_sessions == 0);

    CHECK(next_delivery(source, frame) == NextFrame::frame_after_reconnect);
    CHECK(camera.opens == 2);
    CHECK(camera.open_sessions == 1);
}

TEST_CASE("reconnecting source: a device that opens but delivers nothing stays lost, and is reopened") {
    ScriptedCamera camera;
    camera.openings = {{"", {frame_event(), error_event("/dev/video0: the device reports an error")}},
                       {"", {}},  // opens, then only timeouts (a loopback device whose writer has gone)
                       {"", {frame_event()}}};
    ReconnectingSource source("v4l2:/dev/video0", test_config(), camera.opener(), camera.clock);

    Frame frame;
    CHECK(next_delivery(source, frame) == NextFrame::frame);
    auto lost = source.next(frame);
    REQUIRE(lost.ok());
    CHECK(source.link_status().link == CameraLink::lost);
    // Reopened after 0.5 s; it waits for frames in vain and stays lost until the stall timeout closes it.
    while (camera.opens < 2) REQUIRE(source.next(frame).ok());
    CHECK(source.link_status().link == CameraLink::lost);
    CHECK(source.link_status().detail == "opened, waiting for its first frame");
    const double opened_at = camera.clock.now().seconds() - 0.2;  // the open, then one wait of the poll timeout
    while (camera.open_sessions == 1) {
        CHECK(source.link_status().link == CameraLink::lost);
        REQUIRE(source.next(frame).ok());
    }
    const double closed_at = camera.clock.now().seconds();
    CHECK(closed_at - opened_at == doctest::Approx(1.2));  // 6 waits of 0.2 s pass the 1 s stall timeout
    CHECK(source.link_status().detail == "no frame for 1 s");
    // Its waits kept doubling, as nothing streamed: 1 s until the next open, which brings frames.
    CHECK(next_delivery(source, frame) == NextFrame::frame_after_reconnect);
    CHECK(camera.clock.now().seconds() - closed_at == doctest::Approx(1.0 + 0.05));
    CHECK(source.link_status().link == CameraLink::streaming);
    CHECK(source.counters().reconnects == 1);
}
