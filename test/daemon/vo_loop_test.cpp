#include <doctest/doctest.h>

#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "daemon/vo_loop.hpp"
#include "ipc/lcm_subscriber/vo_subscriber.hpp"
#include "test/support/data.hpp"
#include "test/support/fake_notify_socket.hpp"
#include "test/support/ring_name.hpp"
#include "vo/scale/scale_estimator.hpp"

using kuupvo::FakeClock;
using kuupvo::Frame;
using kuupvo::Timestamp;
using kuupvo::daemon::CaptureState;
using kuupvo::daemon::FrameBudget;
using kuupvo::daemon::LoopConfig;
using kuupvo::daemon::SystemdNotifier;
using kuupvo::daemon::VoLoop;

namespace {
constexpr std::int64_t kMs = 1'000'000;
constexpr int kSide = 16;  ///< the test frames are kSide x kSide grey

/// Stands in for vo::Pipeline where the test is about time, not images: each frame's work takes cost_ms(level) on
/// the fake clock, and every frame is tracked with a pose that encodes its sequence. Every fourth frame is a
/// keyframe, whose map refinement then takes refine_ms. With a scale config, the real scale stage
/// (vo::ScaleEstimator) runs on these poses, as the pipeline's last stage does.
class TimedPipeline final : public kuupvo::vo::Pipeline {
public:
    TimedPipeline(FakeClock& clock, std::function<std::int64_t(int level)> cost_ms,
                  std::optional<kuupvo::vo::ScaleConfig> scale)
        : clock_(clock), cost_ms_(std::move(cost_ms)) {
        if (scale) scale_.emplace(*scale);
    }

    const kuupvo::vo::Odometry& process(const Frame& frame) override {
        const std::int64_t cost = cost_ms_(level_);
        clock_.advance_ns(cost * kMs);
        odometry_ = kuupvo::vo::Odometry{};
        odometry_.capture_time = frame.capture_time;
        odometry_.sequence = frame.sequence;
        odometry_.state = kuupvo::vo::TrackingState::tracking;
        odometry_.has_pose = true;
        odometry_.T_w_c =
            kuupvo::Pose(Eigen::Quaterniond::Identity(), Eigen::Vector3d(static_cast<double>(frame.sequence), 0, 0));
        odometry_.keyframe = frame.sequence % 4 == 0;
        odometry_.keyframe_rule =
            odometry_.keyframe ? kuupvo::vo::KeyframeRule::median_distance : kuupvo::vo::KeyframeRule::none;
        odometry_.features = 100;
        odometry_.inliers = 80;
        odometry_.times[kuupvo::vo::Stage::total] = static_cast<double>(cost);
        if (scale_) odometry_.metric = scale_->update(odometry_);
        processed.push_back(static_cast<std::int64_t>(frame.sequence));
        return odometry_;
    }
    bool add_wheel(const kuupvo::WheelOdometrySample& sample) override { return scale_ && scale_->add_wheel(sample); }
    void defer_map_refinement(bool) override {}
    kuupvo::Result<bool> refine_map() override {
        const auto sequence = static_cast<std::int64_t>(odometry_.sequence);
        if (!odometry_.keyframe || (!refined.empty() && refined.back() == sequence)) return false;
        clock_.advance_ns(refine_ms * kMs);
        odometry_.times[kuupvo::vo::Stage::motion] += static_cast<double>(refine_ms);
        odometry_.times[kuupvo::vo::Stage::total] += static_cast<double>(refine_ms);
        refined.push_back(sequence);
        return true;
    }
    void reset() override { ++resets; }
    void set_load_level(int level, int max_level) override {
        level_ = level;
        load_levels.emplace_back(level, max_level);
    }
    const std::string& last_error() const override { return error_; }

    std::vector<std::int64_t> processed;  ///< sequences, in order
    std::vector<std::int64_t> refined;    ///< keyframes whose map refinement ran, in order
    std::int64_t refine_ms = 0;
    std::vector<std::pair<int, int>> load_levels;  ///< every set_load_level call
    int resets = 0;

private:
    FakeClock& clock_;
    std::function<std::int64_t(int)> cost_ms_;
    int level_ = 0;
    std::optional<kuupvo::vo::ScaleEstimator> scale_;
    kuupvo::vo::Odometry odometry_;
    std::string error_;
};

/// A VO loop on a fake clock with everything around it real: a frame ring, LCM over memq:// with a subscriber,
/// systemd's notify protocol on a fake socket.
struct LoopRig {
    FakeClock clock;
    kuupvo::test::RingName ring;
    std::unique_ptr<kuupvo::ipc::FrameRingWriter> writer;
    std::unique_ptr<kuupvo::ipc::FrameRingReader> reader;
    std::unique_ptr<kuupvo::ipc::LcmPublisher> lcm;
    std::vector<kuupvo::pose_t> poses;
    std::vector<kuupvo::status_t> statuses;
    std::unique_ptr<kuupvo::ipc::VoSubscriber> subscriber;
    kuupvo::test::TempDir dir;
    kuupvo::test::FakeNotifySocket notify;
    SystemdNotifier notifier;
    kuupvo::daemon::TrajectoryRecorder trajectory;
    kuupvo::daemon::RunSummary summary;
    TimedPipeline pipeline;
    std::optional<FrameBudget> budget;
    std::unique_ptr<kuupvo::daemon::LoopReporter> reporter;
    std::unique_ptr<VoLoop> loop;
    std::int64_t next_frame = 0;  ///< the camera's next frame
    std::vector<std::string> notified;

    /// The camera runs at 20 Hz (a 50 ms budget unless `config` sets one); WATCHDOG_USEC 400 ms pings every 200 ms.
    LoopRig(const char* tag, std::function<std::int64_t(int)> cost_ms, const LoopConfig& config = LoopConfig{},
            kuupvo::daemon::LatencyOrigin latency_origin = kuupvo::daemon::LatencyOrigin::ring_write,
            std::optional<kuupvo::vo::ScaleConfig> scale = std::nullopt)
        : ring(tag),
          notify(dir.file("notify"), "400000"),
          notifier(SystemdNotifier::from_environment()),
          pipeline(clock, std::move(cost_ms), scale) {
        auto made_writer = kuupvo::ipc::FrameRingWriter::create({ring.name, 8, kSide * kSide}, clock.now().ns);
        REQUIRE_MESSAGE(made_writer.ok(), made_writer.message());
        writer = std::move(*made_writer);
        auto made_reader = kuupvo::ipc::FrameRingReader::open(ring.name);
        REQUIRE(made_reader.ok());
        reader = std::move(*made_reader);
        kuupvo::ipc::LcmConfig lcm_config;
        lcm_config.url = "memq://";
        auto made_lcm = kuupvo::ipc::LcmPublisher::create(lcm_config);
        REQUIRE(made_lcm.ok());
        lcm = std::move(*made_lcm);
        subscriber = std::make_unique<kuupvo::ipc::VoSubscriber>(
            lcm->connection(), lcm_config.channels,
            kuupvo::ipc::VoHandlers{[this](const kuupvo::pose_t& p) { poses.push_back(p); },
                                    [this](const kuupvo::status_t& s) { statuses.push_back(s); }});
        REQUIRE(notify.bound());
        auto made_budget = FrameBudget::create(config, 20.0);
        REQUIRE(made_budget.ok());
        budget.emplace(std::move(*made_budget));
        reporter =
            std::make_unique<kuupvo::daemon::LoopReporter>(notifier, lcm.get(), summary, *budget, 1.0, clock.now());
        loop = std::make_unique<VoLoop>(*reader, pipeline, *budget,
                                        kuupvo::daemon::VoLoopSinks{lcm.get(), trajectory, summary, *reporter}, clock,
                                        kuupvo::daemon::VoLoopOptions{nullptr, 2.0, latency_origin});
    }

    /// The camera writes frame n into the ring; its dataset time is n * 50 ms.
    void camera_writes(std::int64_t n) {
        Frame frame;
        frame.image = cv::Mat(kSide, kSide, CV_8UC1, cv::Scalar(static_cast<double>(n % 256)));
        frame.sequence = static_cast<std::uint64_t>(n);
        frame.capture_time = Timestamp::from_ns(n * 50 * kMs);
        frame.source = "test";
        REQUIRE(writer->write(frame, clock.now().ns).ok());
    }

    /// Runs the camera until frame `until` - 1 (frame n arrives at n * 50 ms) with the loop taking the newest
    /// frame whenever it is free and ticking after every frame and whenever it waits.
    void run_camera(std::int64_t until) {
        while (true) {
            while (next_frame < until && next_frame * 50 * kMs <= clock.now().ns) camera_writes(next_frame++);
            drain_notify();
            if (loop->process_newest()) {
                reporter->tick(clock.now());
                continue;
            }
            if (next_frame >= until) break;
            clock.set(Timestamp::from_ns(next_frame * 50 * kMs));  // idle until the next frame arrives
            reporter->tick(clock.now());
        }
        drain_lcm();
    }

    void drain_lcm() {
        while (lcm->connection().handleTimeout(0) > 0) {
        }
    }

    /// The notify socket's queue is short (systemd reads it at once): the rig keeps reading it into `notified`.
    void drain_notify() {
        for (std::string& message : notify.received()) notified.push_back(std::move(message));
    }
    /// Everything sent to the notify socket since the last call.
    std::vector<std::string> take_notified() {
        drain_notify();
        return std::exchange(notified, {});
    }

    std::vector<std::int64_t> pose_sequences() const {
        std::vector<std::int64_t> out;
        for (const auto& p : poses) out.push_back(p.frame_sequence);
        return out;
    }
};

/// Messages that start with `prefix`.
int count_of(const std::vector<std::string>& messages, const std::string& prefix) {
    int n = 0;
    for (const auto& m : messages) n += m.rfind(prefix, 0) == 0 ? 1 : 0;
    return n;
}
}  // namespace

TEST_CASE("vo loop: a slow pipeline drops exactly the frames it had no time for, and every count adds up") {
    LoopRig rig("slow", [](int) { return 120; });
    rig.run_camera(20);
    // 120 ms per frame against frames every 50 ms: free at 0, 120, 240, ... ms, it takes the newest each time.
    const std::vector<std::int64_t> expected{0, 2, 4, 7, 9, 12, 14, 16, 19};
    CHECK(rig.pipeline.processed == expected);
    CHECK(rig.pose_sequences() == expected);  // one VO_POSE per processed frame
    const auto& c = rig.budget->counters();
    CHECK(c.captured == 20);
    CHECK(c.processed == 9);
    CHECK(c.dropped == 11);
    CHECK(c.overruns == 9);

    rig.reporter->finish(rig.clock.now());
    rig.drain_lcm();
    REQUIRE(rig.statuses.size() >= 2);
    for (const auto& s : rig.statuses) CHECK(s.frames_captured == s.frames_processed + s.frames_dropped);
    const kuupvo::status_t& last = rig.statuses.back();
    CHECK(int{last.state} == int{kuupvo::status_t::STATE_STOPPING});
    CHECK(last.frames_captured == 20);
    CHECK(last.frames_processed == 9);
    CHECK(last.frames_dropped == 11);
    CHECK(last.overruns == 9);
    CHECK(last.loop_budget_ms == doctest::Approx(50.0));
    CHECK(last.keyframes == 4);  // frames 0, 4, 12 and 16
    CHECK(last.last_keyframe_rule == "median_distance");
    CHECK(rig.trajectory.frames_with_pose() == 9);
    CHECK(rig.trajectory.frames() == 20);  // KITTI lines: the dropped frames repeat the last pose

    // Latency from the ring write to the pose's publication: this rig's camera writes a frame when the loop is
    // free to look, so each one's latency is its 120 ms of work.
    const auto latency = rig.summary.latency_stats();
    CHECK(latency.count == 9);
    CHECK(latency.mean == doctest::Approx(120.0));
    CHECK(latency.p99 == doctest::Approx(120.0));
}

TEST_CASE("vo loop: a keyframe's map refinement runs after its pose is out: in its budget, not in its latency") {
    // Latency from the exposure: the rig writes a frame into the ring only when the loop looks for one.
    LoopRig rig(
        "refine", [](int) { return 10; }, LoopConfig{}, kuupvo::daemon::LatencyOrigin::capture_time);
    rig.pipeline.refine_ms = 60;
    rig.run_camera(16);
    // Frame 0 is published at 10 ms, then refined until 70 ms; frame 1 (at 50 ms) waits for that, is published at
    // 80 ms, and the loop is idle again when frame 2 arrives: nothing is dropped.
    CHECK(rig.pipeline.refined == std::vector<std::int64_t>{0, 4, 8, 12});
    const auto& c = rig.budget->counters();
    CHECK(c.processed == 16);
    CHECK(c.dropped == 0);
    CHECK(c.overruns == 4);  // the keyframes' 70 ms against the 50 ms budget
    const auto latency = rig.summary.latency_stats();
    CHECK(latency.count == 16);
    CHECK(latency.median == doctest::Approx(10.0).epsilon(0.005));  // keyframes too: 70 ms with the refinement first
    CHECK(latency.mean == doctest::Approx((12 * 10.0 + 4 * 30.0) / 16));
    // The refinement is the frame's work: in its motion and total times.
    const auto motion = rig.summary.stage_stats(kuupvo::vo::Stage::motion);
    CHECK(motion.mean == doctest::Approx(4 * 60.0 / 16));
    CHECK(rig.summary.stage_stats(kuupvo::vo::Stage::total).mean == doctest::Approx((16 * 10.0 + 4 * 60.0) / 16));
}

TEST_CASE("vo loop: a live camera's latency counts from the exposure, in the summary and in VO_STATUS") {
    LoopRig rig(
        "latency", [](int) { return 120; }, LoopConfig{}, kuupvo::daemon::LatencyOrigin::capture_time);
    rig.run_camera(20);
    rig.reporter->finish(rig.clock.now());
    rig.drain_lcm();
    // Frames 0, 2, 4, 7, 9, 12, 14, 16 and 19 were exposed at 0, 100, 200, 350, 450, 600, 700, 800 and 950 ms and
    // their poses published at 120, 240, ..., 1080 ms.
    const auto latency = rig.summary.latency_stats();
    CHECK(latency.count == 9);
    CHECK(latency.mean == doctest::Approx(1250.0 / 9));
    CHECK(latency.median == doctest::Approx(140.0).epsilon(0.005));
    CHECK(latency.p99 == doctest::Approx(160.0).epsilon(0.005));
    float largest = 0;
    std::int64_t counted = 0;
    for (const auto& s : rig.statuses) {
        largest = std::max(largest, s.latency_max_ms);
        if (s.latency_mean_ms > 0) counted += 1;
        if (s.latency_mean_ms > 0) CHECK(s.latency_mean_ms >= 120.0f);
        CHECK(s.latency_mean_ms <= 160.0f);
    }
    CHECK(counted >= 1);
    CHECK(largest == doctest::Approx(160.0));
}

TEST_CASE("vo loop: a pipeline within its budget drops nothing and never overruns") {
    LoopRig rig("fast", [](int) { return 30; });
    rig.run_camera(20);
    CHECK(rig.pipeline.processed.size() == 20);
    CHECK(rig.poses.size() == 20);
    const auto& c = rig.budget->counters();
    CHECK(c.captured == 20);
    CHECK(c.processed == 20);
    CHECK(c.dropped == 0);
    CHECK(c.overruns == 0);
}

TEST_CASE("vo loop: READY after the first frame, STATUS each period, WATCHDOG only while frames get processed") {
    LoopRig rig("notify", [](int) { return 120; });
    // Before any frame: the first status says starting, and READY=1 is not sent.
    rig.reporter->tick(rig.clock.now());
    rig.drain_lcm();
    REQUIRE(rig.statuses.size() == 1);
    CHECK(int{rig.statuses[0].state} == int{kuupvo::status_t::STATE_STARTING});
    auto before = rig.take_notified();
    CHECK(count_of(before, "READY=1") == 0);

    rig.run_camera(20);  // 1.08 s of fake time, a tick every 120 ms
    auto running = rig.take_notified();
    REQUIRE(!running.empty());
    CHECK(running[0] == "READY=1");
    CHECK(count_of(running, "READY=1") == 1);
    // WatchdogSec 0.4 s: at most one ping per 0.2 s, each after progress. The first went out at 0 s with the
    // "starting" status; with a tick every 120 ms the next ones come at 0.24, 0.48, 0.72 and 0.96 s.
    CHECK(count_of(running, "WATCHDOG=1") == 4);
    CHECK(count_of(running, "STATUS=tracking: ") == 1);  // at 1.08 s, one period after the status at 0 s

    // The camera stalls. The frame processed at 1.08 s is progress since the ping at 0.96 s, so one more ping goes
    // out once 0.2 s have passed; after that the loop ticks on for 3 s, processes nothing and never pings, while its
    // status still goes out once a second.
    const auto tick_idle = [&](int ticks) {
        for (int i = 0; i < ticks; ++i) {
            rig.drain_notify();
            rig.clock.advance_ns(100 * kMs);
            CHECK_FALSE(rig.loop->process_newest());
            rig.reporter->tick(rig.clock.now());
        }
    };
    tick_idle(3);  // to 1.38 s
    CHECK(count_of(rig.take_notified(), "WATCHDOG=1") == 1);
    tick_idle(30);  // to 4.38 s
    auto stuck = rig.take_notified();
    CHECK(count_of(stuck, "WATCHDOG=1") == 0);
    CHECK(count_of(stuck, "STATUS=tracking: ") == 3);  // at 2.08, 3.08 and 4.08 s
    CHECK(stuck.size() == 3);

    // Frames again: the next processed frame pings at once.
    rig.run_camera(22);
    CHECK(count_of(rig.take_notified(), "WATCHDOG=1") == 1);

    rig.reporter->finish(rig.clock.now());
    auto stopping = rig.take_notified();
    REQUIRE(!stopping.empty());
    CHECK(stopping.back() == "STOPPING=1");
}

TEST_CASE("vo loop: frames written before the loop's first read count as dropped") {
    LoopRig rig("early", [](int) { return 10; });
    for (int n = 0; n < 3; ++n) rig.camera_writes(n);
    REQUIRE(rig.loop->process_newest());
    CHECK(rig.pipeline.processed == std::vector<std::int64_t>{2});
    CHECK(rig.budget->counters().captured == 3);
    CHECK(rig.budget->counters().dropped == 2);
    CHECK(rig.loop->frames_consumed() == 3);
    CHECK_FALSE(rig.loop->process_newest());  // nothing newer
}

TEST_CASE("vo loop: load shedding drives the pipeline's load level, and a reload can switch it off") {
    LoopConfig config;
    config.load_shedding.enabled = true;
    config.load_shedding.max_level = 3;
    config.load_shedding.overruns_to_raise = 2;
    config.load_shedding.slack_frames_to_lower = 4;
    // 90 ms per frame at full quality against the 50 ms budget; each level saves 20 ms, so level 2 fits.
    LoopRig rig(
        "shed", [](int level) { return 90 - 20 * level; }, config);
    rig.run_camera(40);
    CHECK(rig.budget->shedding_level() == 2);
    const std::vector<std::pair<int, int>> raised{{1, 3}, {2, 3}};
    CHECK(rig.pipeline.load_levels == raised);

    LoopConfig off = config;
    off.load_shedding.enabled = false;
    REQUIRE(rig.loop->apply(off).ok());
    rig.reporter->set_status_hz(2.0);
    CHECK(rig.budget->shedding_level() == 0);
    REQUIRE(rig.pipeline.load_levels.size() == 3);
    CHECK(rig.pipeline.load_levels.back() == std::pair<int, int>{0, 3});

    // A larger fixed budget: the same work no longer overruns.
    LoopConfig fixed;
    fixed.budget_ms = 200;
    REQUIRE(rig.loop->apply(fixed).ok());
    rig.reporter->set_status_hz(1.0);
    CHECK(rig.budget->budget_ms() == doctest::Approx(200.0));
    const auto overruns = rig.budget->counters().overruns;
    rig.run_camera(50);  // 90 ms per frame is within 200 ms
    CHECK(rig.budget->counters().overruns == overruns);
}

TEST_CASE("vo loop: the first frame after a camera reconnection restarts tracking once") {
    LoopRig rig("reconnect", [](int) { return 10; });
    rig.run_camera(3);
    CHECK(rig.pipeline.resets == 0);
    CaptureState capture;
    capture.reconnected_at = 3;  // ring index of the first frame after the camera came back
    rig.loop->update_capture(capture);
    rig.run_camera(6);
    CHECK(rig.pipeline.resets == 1);
}

TEST_CASE(
    "vo loop: a camera missing at start gives READY, camera_lost status with the reason, and a fed watchdog "
    "while the capture thread keeps trying; then it streams") {
    LoopRig rig("camera-away", [](int) { return 10; });
    CaptureState capture;
    capture.link = {kuupvo::capture::CameraLink::waiting, "/dev/video0: cannot open: No such file or directory"};
    // The capture thread's source answers without a frame once per 100 ms (its poll timeout) for 3 s.
    for (int i = 0; i < 30; ++i) {
        capture.camera_waits = static_cast<std::uint64_t>(i + 1);
        rig.loop->update_capture(capture);
        CHECK_FALSE(rig.loop->process_newest());
        rig.reporter->tick(rig.clock.now());
        rig.drain_notify();
        rig.clock.advance_ns(100 * kMs);
    }
    rig.drain_lcm();
    auto away = rig.take_notified();
    REQUIRE(!away.empty());
    CHECK(away[0] == "READY=1");  // systemd sees the service up, not a start that times out
    CHECK(count_of(away, "READY=1") == 1);
    CHECK(count_of(away, "STATUS=camera lost: ") == 3);  // at 0, 1 and 2 s
    CHECK(away[1].find("; camera: /dev/video0: cannot open: No such file or directory") != std::string::npos);
    // Pings every 0.2 s (WatchdogSec 0.4 s): at 0, 0.2, ..., 2.8 s.
    CHECK(count_of(away, "WATCHDOG=1") == 15);
    REQUIRE(rig.statuses.size() == 3);
    for (const auto& s : rig.statuses) CHECK(int{s.state} == int{kuupvo::status_t::STATE_CAMERA_LOST});

    // The camera appears: a first start, no reconnection, so nothing to reset.
    capture.link = {};
    rig.loop->update_capture(capture);
    rig.next_frame = rig.clock.now().ns / (50 * kMs) + 1;
    rig.run_camera(rig.next_frame + 5);
    CHECK(rig.pipeline.processed.size() == 5);
    CHECK(rig.pipeline.resets == 0);
    CHECK(count_of(rig.take_notified(), "READY=1") == 0);  // once per run
    rig.reporter->tick(Timestamp::from_ns(rig.clock.now().ns + 1000 * kMs));
    rig.drain_lcm();
    CHECK(int{rig.statuses.back().state} == int{kuupvo::status_t::STATE_TRACKING});
}

TEST_CASE(
    "vo loop: poses that moved before the scale's first measurement go out as initialising, counted in the "
    "summary, until vo.scale.first_scale_wait_s has passed") {
    // The fake pipeline's keyframes carry no points, so the camera height never measures; no wheels.
    kuupvo::vo::ScaleConfig scale_config;
    scale_config.first_scale_wait_s = 0.3;
    LoopRig rig(
        "scalewait", [](int) { return std::int64_t{10}; }, LoopConfig{}, kuupvo::daemon::LatencyOrigin::ring_write,
        scale_config);
    rig.run_camera(12);
    REQUIRE(rig.poses.size() == 12);
    const int tracking = kuupvo::pose_t::STATE_TRACKING, initialising = kuupvo::pose_t::STATE_INITIALISING;
    // Frame 0 is the origin, the same in any unit. Frame 1 (at 0.05 s) is the first to have moved, so the wait ends
    // at 0.35 s: frames 1 to 6 are withheld.
    CHECK(rig.poses[0].tracking_state == tracking);
    for (int k = 1; k <= 6; ++k) {
        CAPTURE(k);
        CHECK(rig.poses[static_cast<std::size_t>(k)].tracking_state == initialising);
        CHECK(rig.poses[static_cast<std::size_t>(k)].position[0] == 0.0);
    }
    for (int k = 7; k < 12; ++k) {
        CAPTURE(k);
        CHECK(rig.poses[static_cast<std::size_t>(k)].tracking_state == tracking);
        CHECK_FALSE(rig.poses[static_cast<std::size_t>(k)].scale_is_metric);
        CHECK(rig.poses[static_cast<std::size_t>(k)].position[0] == static_cast<double>(k));  // VO units
    }
    CHECK(rig.summary.with_pose() == 6);
    const auto j = rig.summary.to_json();
    CHECK(j["tracking"]["initialising"] == 6);
    CHECK(j["tracking"]["awaiting_scale"] == 6);
    const std::string report = rig.summary.report();
    CHECK_MESSAGE(report.find("6 initialising (6 tracked, awaiting the first scale); 6 with a pose") !=
                      std::string::npos,
                  report);
}
