// kuupvod as a whole program: signals, systemd's notify protocol, a bad config, and LCM end to end. The tests run
// build/bin/kuupvod on kitti-mini-straight's 51 frames at realtime pace, each with its own frame ring, and without
// --replay on a camera that is missing (a real camera is the system test's, test/system/).
#include <doctest/doctest.h>

#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

#include <lcm/lcm-cpp.hpp>
#include <nlohmann/json.hpp>

#include "common/trajectory/trajectory_io.hpp"
#include "ipc/lcm_subscriber/vo_subscriber.hpp"
#include "kuupvo/status_t.hpp"
#include "test/support/child_process.hpp"
#include "test/support/data.hpp"
#include "test/support/fake_notify_socket.hpp"
#include "test/support/network_namespace.hpp"
#include "test/support/ring_name.hpp"

namespace fs = std::filesystem;
using kuupvo::test::built_program;
using kuupvo::test::ChildProcess;
using kuupvo::test::read_text;

namespace {
const bool kHaveKitti = kuupvo::test::has_data("kitti-mini-straight");
constexpr int kKittiFrames = 51;
constexpr const char* kMulticastUrl = "udpm://239.255.76.67:7667?ttl=0";

/// config/kitti.json with this test's frame ring and LCM URL, and `patch` merged over it.
std::string write_config(const kuupvo::test::TempDir& dir, const kuupvo::test::RingName& ring, const std::string& url,
                         const nlohmann::json& patch = nlohmann::json::object()) {
    nlohmann::json config = nlohmann::json::parse(read_text(kuupvo::test::source_path("config/kitti.json")));
    config["frame_ring"]["name"] = ring.name;
    config["lcm"]["url"] = url;
    config.merge_patch(patch);
    const std::string file = dir.file("kuupvod.json");
    kuupvo::test::write_file(file, config.dump(2));
    return file;
}

/// kuupvod replaying `path` at realtime pace.
std::vector<std::string> kuupvod_replay(const std::string& config, const std::string& path,
                                        const std::vector<std::string>& more = {}) {
    std::vector<std::string> argv{built_program("kuupvod"), "--config", config, "--replay", path, "--pace", "realtime"};
    argv.insert(argv.end(), more.begin(), more.end());
    return argv;
}

/// kitti-mini-straight's images as a plain image folder (links), which replays at replay.fps.
std::string kitti_image_folder(const kuupvo::test::TempDir& dir) {
    const fs::path folder = dir.file("frames");
    fs::create_directories(folder);
    for (const auto& entry :
         fs::directory_iterator(fs::path(kuupvo::test::data_path("kitti-mini-straight")) / "image_0"))
        fs::create_symlink(entry.path(), folder / entry.path().filename());
    return folder.string();
}

/// The counts of the summary's "loop" line: captured, processed, dropped, overruns; empty when it is missing.
std::vector<long> loop_counts(const std::string& summary) {
    const auto at = summary.find("  loop ");
    long captured = 0, processed = 0, dropped = 0, overruns = 0;
    if (at == std::string::npos ||
        std::sscanf(summary.c_str() + at, " loop %ld captured = %ld processed + %ld dropped; %ld overruns", &captured,
                    &processed, &dropped, &overruns) != 4)
        return {};
    return {captured, processed, dropped, overruns};
}

/// The summary's count of frames with a pose ("...; 32 with a pose (97.0%)"); -1 when it is missing.
long frames_with_pose(const std::string& summary) {
    const auto at = summary.find(" with a pose");
    if (at == std::string::npos) return -1;
    const auto start = summary.find_last_of(' ', at - 1);
    return std::stol(summary.substr(start + 1, at - start - 1));
}

/// Messages that start with `prefix`.
int count_of(const std::vector<std::string>& messages, const std::string& prefix) {
    int n = 0;
    for (const auto& m : messages) n += m.rfind(prefix, 0) == 0 ? 1 : 0;
    return n;
}
}  // namespace

TEST_CASE(
    "kuupvod: SIGKILL mid-replay leaves the trajectory of the frames processed so far, parseable, and a summary "
    "JSON; the files of an earlier run were replaced at the start" *
    doctest::skip(!kHaveKitti)) {
    kuupvo::test::TempDir dir;
    kuupvo::test::RingName ring("sigkill");
    // As in the SIGTERM test: the folder at 2 frames a second, so that the kill surely comes mid-run.
    const nlohmann::json slow_folder = {{"replay", {{"format", "folder"}, {"fps", 2.0}}},
                                        {"camera", {{"width", 1226}, {"height", 370}}},
                                        {"lcm", {{"enabled", false}}}};
    const std::string config = write_config(dir, ring, "memq://", slow_folder);
    const std::string trajectory = dir.file("estimate.tum"), summary = dir.file("summary.json");
    kuupvo::test::write_file(trajectory, "0 an older run's trajectory\n");
    kuupvo::test::write_file(summary, "{\"older\": true}\n");
    ChildProcess kuupvod(kuupvod_replay(config, kitti_image_folder(dir),
                                        {"--trajectory", trajectory, "--summary-json", summary}),
                         dir.file("stdout"), dir.file("stderr"));
    // Wait (a minute at most, for a slow build) until a few poses are out.
    std::size_t poses_seen = 0;
    for (int wait = 0; wait < 600 && poses_seen < 4; ++wait) {
        usleep(100'000);
        auto so_far = kuupvo::read_trajectory(trajectory, kuupvo::TrajectoryFormat::tum);
        if (so_far) poses_seen = so_far->size();
    }
    REQUIRE_MESSAGE(poses_seen >= 4, read_text(dir.file("stderr")));
    REQUIRE(kuupvod.send(SIGKILL));
    CHECK_FALSE(kuupvod.wait_exit(10.0));
    CHECK(kuupvod.killed_by() == SIGKILL);

    auto estimate = kuupvo::read_trajectory(trajectory, kuupvo::TrajectoryFormat::tum);
    REQUIRE_MESSAGE(estimate.ok(), estimate.message());
    MESSAGE(estimate->size() << " poses in the trajectory after SIGKILL");
    CHECK(estimate->size() >= poses_seen);
    CHECK(estimate->size() < static_cast<std::size_t>(kKittiFrames));
    CHECK(read_text(trajectory).find("older") == std::string::npos);
    const auto written = nlohmann::json::parse(read_text(summary));
    CHECK_FALSE(written.contains("older"));
    CHECK(written["complete"] == false);
}

TEST_CASE(
    "kuupvod: a folder replay whose images are not of the camera block's size fails at the first frame, naming "
    "both sizes" *
    doctest::skip(!kHaveKitti)) {
    kuupvo::test::TempDir dir;
    kuupvo::test::RingName ring("wrongsize");
    // kitti-mini-straight's images are 1226x370; the camera block says 1280x720.
    const nlohmann::json folder = {{"replay", {{"format", "folder"}}},
                                   {"camera", {{"width", 1280}, {"height", 720}}},
                                   {"lcm", {{"enabled", false}}}};
    const std::string config = write_config(dir, ring, "memq://", folder);
    ChildProcess kuupvod({built_program("kuupvod"), "--config", config, "--replay", kitti_image_folder(dir)},
                         dir.file("stdout"), dir.file("stderr"));
    const auto code = kuupvod.wait_exit(60.0);
    REQUIRE(code);
    CHECK(*code == 1);
    const std::string err = read_text(dir.file("stderr"));
    CHECK_MESSAGE(err.find("frame 0 is 1226x370, the camera calibration 1280x720") != std::string::npos, err);
}

TEST_CASE(
    "kuupvod: SIGHUP with a bad file (a duplicate key, a NUL, 1e400, nested too deep, bad syntax, an unknown key, "
    "a value out of range) keeps the running config each time, and the daemon runs on" *
    doctest::skip(!kHaveKitti)) {
    kuupvo::test::TempDir dir;
    kuupvo::test::RingName ring("badreload");
    const nlohmann::json slow_folder = {{"replay", {{"format", "folder"}, {"fps", 2.0}}},
                                        {"camera", {{"width", 1226}, {"height", 370}}},
                                        {"lcm", {{"enabled", false}}}};
    const std::string config = write_config(dir, ring, "memq://", slow_folder);
    const std::string good = read_text(config);
    ChildProcess kuupvod(kuupvod_replay(config, kitti_image_folder(dir)), dir.file("stdout"), dir.file("stderr"));
    // SIGHUP ends a process that has not claimed it yet: wait (a minute at most) for the loop to start.
    for (int wait = 0; wait < 600 && read_text(dir.file("stderr")).find("through the frame ring") == std::string::npos;
         ++wait)
        usleep(100'000);
    REQUIRE_MESSAGE(read_text(dir.file("stderr")).find("through the frame ring") != std::string::npos,
                    read_text(dir.file("stderr")));
    // Each file changes the loop budget to 150 ms, and is bad in one way.
    nlohmann::json budget_150 = nlohmann::json::parse(good);
    budget_150["loop"]["budget_ms"] = 150;
    const std::string with_budget = budget_150.dump(2);
    const std::string deep = std::string(100, '[') + std::string(100, ']');
    const std::vector<std::pair<std::string, std::string>> bad_files{
        {with_budget.substr(0, with_budget.rfind('}')) + ", \"loop\": {\"budget_ms\": 150}}", "appears twice"},
        {with_budget.substr(0, with_budget.rfind('}')) + ", \"name\": \"a\\u0000b\"}", "NUL character"},
        {with_budget.substr(0, with_budget.rfind('}')) + ", \"x\": 1e400}", "not valid JSON"},
        {with_budget.substr(0, with_budget.rfind('}')) + ", \"x\": " + deep + "}", "nested deeper"},
        {with_budget.substr(0, with_budget.rfind('}')) + ", }", "not valid JSON"},
        {with_budget.substr(0, with_budget.rfind('}')) + ", \"no_such_key\": 1}", "no_such_key"},
        {good.substr(0, good.rfind('}')) + ", \"loop\": {\"budget_ms\": -5}}", "loop.budget_ms"},
    };
    std::size_t kept = 0;
    for (const auto& [text, why] : bad_files) {
        kuupvo::test::write_file(config, text);
        REQUIRE(kuupvod.send(SIGHUP));
        // Wait (a minute at most) for this reload's refusal before the next file.
        std::string err;
        for (int wait = 0; wait < 600; ++wait) {
            err = read_text(dir.file("stderr"));
            std::size_t count = 0;
            for (std::size_t at = err.find("keeping the running config"); at != std::string::npos;
                 at = err.find("keeping the running config", at + 1))
                ++count;
            if (count > kept) break;
            usleep(100'000);
        }
        const std::size_t last = err.rfind("SIGHUP: ");
        REQUIRE_MESSAGE(last != std::string::npos, err);
        const std::string refusal = err.substr(last);
        CHECK_MESSAGE(refusal.find("keeping the running config") != std::string::npos, err);
        CHECK_MESSAGE(refusal.find(why) != std::string::npos, refusal);
        CHECK_MESSAGE(refusal.find(config) != std::string::npos, refusal);
        ++kept;
    }
    REQUIRE(kuupvod.send(SIGTERM));
    const auto code = kuupvod.wait_exit(60.0);
    REQUIRE(code);
    CHECK(*code == 0);
    const std::string summary = read_text(dir.file("stdout"));
    CHECK(summary.find("150.0 ms budget") == std::string::npos);
    CHECK(read_text(dir.file("stderr")).find("SIGHUP: reloaded") == std::string::npos);
}

TEST_CASE(
    "kuupvod: READY, STATUS, periodic WATCHDOG; SIGHUP reloads, SIGUSR1 logs; SIGTERM mid-run: STOPPING, "
    "exit 0, a whole trajectory" *
    doctest::skip(!kHaveKitti)) {
    kuupvo::test::TempDir dir;
    kuupvo::test::RingName ring("sigterm");
    kuupvo::test::FakeNotifySocket notify(dir.file("notify"), "1000000");  // WatchdogSec=1: a ping per 0.5 s
    REQUIRE(notify.bound());
    const std::string lcm_log = dir.file("vo.lcmlog");
    // The KITTI images as a plain folder at 2 frames a second (25 s), so that the signals surely come mid-run
    // however slow the build (a sanitizer build); the test stops it after a few seconds. A folder brings no
    // calibration: the camera block gets kitti-mini-straight's image size.
    const nlohmann::json slow_folder = {{"replay", {{"format", "folder"}, {"fps", 2.0}}},
                                        {"camera", {{"width", 1226}, {"height", 370}}}};
    const std::string config = write_config(dir, ring, "file://" + lcm_log + "?mode=w", slow_folder);
    const std::string frames = kitti_image_folder(dir);
    ChildProcess kuupvod(kuupvod_replay(config, frames, {"--trajectory", dir.file("estimate.tum")}), dir.file("stdout"),
                         dir.file("stderr"));

    std::vector<std::string> messages = notify.receive_until("READY=1", 60.0);
    REQUIRE_MESSAGE(!messages.empty(), read_text(dir.file("stderr")));
    REQUIRE_MESSAGE(messages.back() == "READY=1", read_text(dir.file("stderr")));
    // SIGHUP with a changed file: the loop budget changes live, the VO's feature count needs a restart.
    nlohmann::json changed = nlohmann::json::parse(read_text(config));
    changed["loop"]["budget_ms"] = 150;
    changed["vo"]["features"]["max_features"] = 500;
    kuupvo::test::write_file(config, changed.dump(2));
    REQUIRE(kuupvod.send(SIGHUP));
    REQUIRE(kuupvod.send(SIGUSR1));
    // Two pings after READY: the watchdog is fed while frames get processed.
    for (int ping = 0; ping < 2; ++ping) {
        auto more = notify.receive_until("WATCHDOG=1", 10.0);
        messages.insert(messages.end(), more.begin(), more.end());
        REQUIRE_MESSAGE(messages.back() == "WATCHDOG=1", read_text(dir.file("stderr")));
    }

    // A second kuupvod on the same ring is refused while this one writes it.
    {
        const std::string second_config = dir.file("second.json");
        nlohmann::json second = nlohmann::json::parse(read_text(config));
        second["lcm"]["url"] = "memq://";
        kuupvo::test::write_file(second_config, second.dump());
        ChildProcess intruder(kuupvod_replay(second_config, frames), dir.file("second.stdout"),
                              dir.file("second.stderr"));
        std::optional<int> code;
        for (int waited = 0; waited < 600 && !code; ++waited) {
            code = intruder.wait_exit(0.1);
            auto more = notify.received();  // the notify socket's queue is short: keep reading it, as systemd does
            messages.insert(messages.end(), more.begin(), more.end());
        }
        CHECK(code == std::optional<int>(1));
        CHECK(read_text(dir.file("second.stderr")).find("frame ring " + ring.name + " is being written by") !=
              std::string::npos);
    }

    REQUIRE(kuupvod.send(SIGTERM));
    const auto code = kuupvod.wait_exit(60.0);
    const std::string err = read_text(dir.file("stderr"));
    REQUIRE_MESSAGE(code.has_value(), err);
    CHECK_MESSAGE(*code == 0, err);
    auto after = notify.received();
    messages.insert(messages.end(), after.begin(), after.end());
    CHECK(count_of(messages, "STATUS=") >= 2);  // starting, then at least one period while running, stopping
    CHECK(count_of(messages, "WATCHDOG=1") >= 3);
    REQUIRE(!messages.empty());
    CHECK(messages.back() == "STOPPING=1");
    CHECK(err.find("SIGTERM: stopping") != std::string::npos);
    CHECK_MESSAGE(err.find("SIGHUP: reloaded " + config +
                           "; applied now: loop.budget_ms; these take effect only "
                           "after a restart: vo.features.max_features") != std::string::npos,
                  err);
    CHECK(err.find("statistics after ") != std::string::npos);

    // Stopped mid-run: fewer frames captured than the dataset has, every one accounted for.
    const std::string summary = read_text(dir.file("stdout"));
    const std::vector<long> counts = loop_counts(summary);
    REQUIRE_MESSAGE(counts.size() == 4, summary);
    CHECK(counts[0] < kKittiFrames);
    CHECK(counts[0] == counts[1] + counts[2]);
    CHECK(summary.find("overruns of the 150.0 ms budget") != std::string::npos);  // the reloaded budget
    // The trajectory file is complete and parses: one line per processed frame with a pose.
    auto estimate = kuupvo::read_trajectory(dir.file("estimate.tum"), kuupvo::TrajectoryFormat::tum);
    REQUIRE_MESSAGE(estimate.ok(), estimate.message());
    CHECK(static_cast<long>(estimate->size()) == frames_with_pose(summary));
    CHECK(!estimate->empty());
    CHECK(static_cast<long>(estimate->size()) <= counts[1]);
    // What a good config opens: the ring stays for its readers, LCM wrote its log.
    CHECK(ring.exists());
    CHECK(fs::exists(lcm_log));
}

TEST_CASE("kuupvod: a bad config exits non-zero naming the key paths, before the ring or LCM exist") {
    kuupvo::test::TempDir dir;
    kuupvo::test::RingName ring("badconfig");
    const std::string lcm_log = dir.file("vo.lcmlog");
    nlohmann::json config;
    config["frame_ring"]["name"] = ring.name;
    config["lcm"]["url"] = "file://" + lcm_log + "?mode=w";  // LCM would create this file at once
    config["loop"]["budget_ms"] = -5;
    config["lcm"]["status_hz"] = 50;
    kuupvo::test::write_file(dir.file("bad.json"), config.dump());
    ChildProcess kuupvod({built_program("kuupvod"), "--config", dir.file("bad.json"), "--replay", dir.path(), "--pace",
                          "realtime"},
                         dir.file("stdout"), dir.file("stderr"));
    const auto code = kuupvod.wait_exit(60.0);
    REQUIRE(code.has_value());
    CHECK(*code == 1);
    const std::string err = read_text(dir.file("stderr"));
    CHECK_MESSAGE(err.find("loop.budget_ms: -5 is not in") != std::string::npos, err);
    CHECK_MESSAGE(err.find("lcm.status_hz: 50 is not in") != std::string::npos, err);
    CHECK_FALSE(ring.exists());
    CHECK_FALSE(fs::exists(lcm_log));
}

TEST_CASE(
    "kuupvod: VO_POSE for every processed frame and VO_STATUS counts that add up, over LCM multicast in a "
    "private network namespace [skipped unless this process may unshare -n, e.g. as root]" *
    doctest::skip(!kHaveKitti || !kuupvo::test::can_make_network_namespace())) {
    kuupvo::test::TempDir dir;
    kuupvo::test::RingName ring("lcm");
    const std::string config = write_config(dir, ring, kMulticastUrl);
    const std::string received = dir.file("received");

    // The child enters a network namespace of its own (so nothing leaves this test), subscribes, then runs kuupvod
    // in it and writes down every message until kuupvod's last status has come.
    const pid_t child = fork();
    REQUIRE(child >= 0);
    if (child == 0) {
        if (!kuupvo::test::enter_private_multicast_namespace()) _exit(10);
        lcm::LCM lcm(kMulticastUrl);
        if (!lcm.good()) _exit(11);
        int exit_code = -1;
        {
            std::ofstream out(received);
            bool stopping = false;
            kuupvo::ipc::VoSubscriber subscriber(
                lcm, kuupvo::ipc::LcmChannelsConfig{},
                {[&](const kuupvo::pose_t& p) { out << "pose " << p.frame_sequence << "\n"; },
                 [&](const kuupvo::status_t& s) {
                     out << "status " << int(s.state) << " " << s.frames_captured << " " << s.frames_processed << " "
                         << s.frames_dropped << " " << s.overruns << "\n";
                     stopping = s.state == kuupvo::status_t::STATE_STOPPING;
                 }});
            ChildProcess kuupvod(kuupvod_replay(config, kuupvo::test::data_path("kitti-mini-straight")),
                                 dir.file("stdout"), dir.file("stderr"));
            for (int waited_ms = 0; waited_ms < 120'000 && !(stopping && exit_code >= 0); waited_ms += 50) {
                lcm.handleTimeout(50);
                if (exit_code < 0) exit_code = kuupvod.wait_exit(0).value_or(-1);
            }
            out << "exit " << exit_code << "\n";
        }
        _exit(0);
    }
    int status = 0;
    REQUIRE(waitpid(child, &status, 0) == child);
    REQUIRE(WIFEXITED(status));
    REQUIRE_MESSAGE(WEXITSTATUS(status) == 0, "10: no namespace or multicast route; 11: LCM did not open");

    std::vector<long> pose_sequences;
    std::vector<std::vector<long>> statuses;  // state, captured, processed, dropped, overruns
    int exit_code = -1;
    std::istringstream lines(read_text(received));
    for (std::string kind; lines >> kind;) {
        if (kind == "pose") {
            long sequence = 0;
            lines >> sequence;
            pose_sequences.push_back(sequence);
        } else if (kind == "status") {
            std::vector<long> s(5);
            for (long& v : s) lines >> v;
            statuses.push_back(s);
        } else if (kind == "exit") {
            lines >> exit_code;
        }
    }
    const std::string err = read_text(dir.file("stderr"));
    CHECK_MESSAGE(exit_code == 0, err);
    REQUIRE_MESSAGE(statuses.size() >= 3, err);  // about 5 s at 1 Hz, and the last one
    for (const auto& s : statuses) CHECK(s[1] == s[2] + s[3]);
    const std::vector<long>& last = statuses.back();
    CHECK(last[0] == int{kuupvo::status_t::STATE_STOPPING});
    CHECK(last[1] == kKittiFrames);                              // every frame captured
    CHECK(last[2] == static_cast<long>(pose_sequences.size()));  // a VO_POSE per processed frame
    for (std::size_t i = 1; i < pose_sequences.size(); ++i) CHECK(pose_sequences[i] > pose_sequences[i - 1]);
    REQUIRE(!pose_sequences.empty());
    CHECK(pose_sequences.front() == 0);
    CHECK(pose_sequences.back() == kKittiFrames - 1);  // the loop ends on the newest frame
    // The daemon's own summary agrees with what went out.
    CHECK(loop_counts(read_text(dir.file("stdout"))) == std::vector<long>{last[1], last[2], last[3], last[4]});
    MESSAGE("kitti-mini-straight at realtime pace: ", last[1], " captured, ", last[2], " processed, ", last[3],
            " dropped, ", last[4], " overruns");
}

namespace {
/// The VO_STATUS messages of an LCM log file, in order.
std::vector<kuupvo::status_t> logged_statuses(const std::string& file) {
    std::vector<kuupvo::status_t> out;
    lcm::LogFile log(file, "r");
    if (!log.good()) return out;
    while (const lcm::LogEvent* event = log.readNextEvent()) {
        kuupvo::status_t status;
        if (event->channel == "VO_STATUS" && status.decode(event->data, 0, event->datalen) == event->datalen)
            out.push_back(status);
    }
    return out;
}

/// The first message that starts with `prefix`; empty when none does.
std::string first_of(const std::vector<std::string>& messages, const std::string& prefix) {
    for (const auto& m : messages)
        if (m.rfind(prefix, 0) == 0) return m;
    return {};
}
}  // namespace

TEST_CASE(
    "kuupvod: without --replay and with the camera missing it is READY, says camera lost and why, keeps the "
    "watchdog fed and retries until SIGTERM stops it cleanly") {
    kuupvo::test::TempDir dir;
    kuupvo::test::RingName ring("nocamera");
    kuupvo::test::FakeNotifySocket notify(dir.file("notify"), "1000000");  // WatchdogSec=1: a ping per 0.5 s
    REQUIRE(notify.bound());
    const std::string lcm_log = dir.file("vo.lcmlog");
    const std::string device = dir.file("video0");  // absent at start
    nlohmann::json config;
    config["frame_ring"]["name"] = ring.name;
    config["lcm"]["url"] = "file://" + lcm_log + "?mode=w";
    config["capture"] = {{"kind", "v4l2"}, {"device", device}, {"retry", {{"initial_s", 0.1}, {"max_s", 0.2}}}};
    kuupvo::test::write_file(dir.file("kuupvod.json"), config.dump(2));
    ChildProcess kuupvod({built_program("kuupvod"), "--config", dir.file("kuupvod.json")}, dir.file("stdout"),
                         dir.file("stderr"));

    std::vector<std::string> messages = notify.receive_until("READY=1", 30.0);
    REQUIRE_MESSAGE(!messages.empty(), read_text(dir.file("stderr")));
    REQUIRE_MESSAGE(messages.back() == "READY=1", read_text(dir.file("stderr")));
    // Three watchdog periods without a camera: the daemon runs on and systemd would see it healthy.
    for (int ping = 0; ping < 6; ++ping) {
        auto more = notify.receive_until("WATCHDOG=1", 10.0);
        messages.insert(messages.end(), more.begin(), more.end());
        REQUIRE_MESSAGE(messages.back() == "WATCHDOG=1", read_text(dir.file("stderr")));
    }
    CHECK_FALSE(kuupvod.wait_exit(0).has_value());
    const std::string missing = first_of(messages, "STATUS=camera lost: ");
    CHECK_MESSAGE(missing.find("; camera: " + device + ": cannot open: No such file or directory") != std::string::npos,
                  missing);

    // Something appears at the path that is no camera: it is still retried, and the status gives the new reason.
    kuupvo::test::write_file(device, "not a video device");
    const std::string not_a_camera = "; camera: " + device + ": not a V4L2 device (VIDIOC_QUERYCAP)";
    bool retried = false;
    for (int waited = 0; waited < 100 && !retried; ++waited) {
        for (const std::string& m : notify.receive_until("", 0.2)) {
            retried = retried || (m.rfind("STATUS=camera lost: ", 0) == 0 && m.find(not_a_camera) != std::string::npos);
            messages.push_back(m);
        }
    }
    CHECK_MESSAGE(retried, read_text(dir.file("stderr")));

    REQUIRE(kuupvod.send(SIGTERM));
    const auto code = kuupvod.wait_exit(30.0);
    const std::string err = read_text(dir.file("stderr"));
    REQUIRE_MESSAGE(code.has_value(), err);
    CHECK_MESSAGE(*code == 0, err);
    auto after = notify.received();
    messages.insert(messages.end(), after.begin(), after.end());
    REQUIRE(!messages.empty());
    CHECK(messages.back() == "STOPPING=1");
    CHECK(count_of(messages, "READY=1") == 1);
    CHECK(err.find("no camera yet: ready") != std::string::npos);

    // VO_STATUS said the same on LCM: starting (the first report may come before the capture thread's first
    // try), then camera lost while it ran, stopping at the end, nothing captured.
    std::vector<kuupvo::status_t> statuses = logged_statuses(lcm_log);
    if (!statuses.empty() && int{statuses.front().state} == int{kuupvo::status_t::STATE_STARTING})
        statuses.erase(statuses.begin());
    REQUIRE(statuses.size() >= 3);
    for (std::size_t i = 0; i + 1 < statuses.size(); ++i)
        CHECK(int{statuses[i].state} == int{kuupvo::status_t::STATE_CAMERA_LOST});
    CHECK(int{statuses.back().state} == int{kuupvo::status_t::STATE_STOPPING});
    CHECK(statuses.back().frames_captured == 0);
    CHECK(statuses.front().message.find("cannot open: No such file or directory") != std::string::npos);
}

TEST_CASE(
    "kuupvod: without --replay, capture.kind replay or a calibration of another size than the camera mode "
    "is refused at start") {
    kuupvo::test::TempDir dir;
    const auto run = [&](const nlohmann::json& config) {
        kuupvo::test::write_file(dir.file("kuupvod.json"), config.dump());
        ChildProcess kuupvod({built_program("kuupvod"), "--config", dir.file("kuupvod.json")}, dir.file("stdout"),
                             dir.file("stderr"));
        const auto code = kuupvod.wait_exit(30.0);
        REQUIRE(code.has_value());
        CHECK(*code == 1);
        return read_text(dir.file("stderr"));
    };
    const nlohmann::json lcm_off = {{"lcm", {{"enabled", false}}}};
    nlohmann::json replay = lcm_off;
    replay["capture"]["kind"] = "replay";
    CHECK(run(replay) ==
          "kuupvod: capture.kind is replay: give --replay PATH to replay a dataset, or set "
          "capture.kind to v4l2 or libcamera to run a camera\n");
    nlohmann::json other_size = lcm_off;
    other_size["capture"] = {{"width", 640}, {"height", 480}};
    CHECK(run(other_size) ==
          "kuupvod: capture.width x capture.height (640x480) differs from camera.width x "
          "camera.height (1280x720): the calibration must be of the mode the camera runs\n");
}

TEST_CASE(
    "kuupvod: --summary-json writes the run's counts, stage times, latency and process totals; an unwritable "
    "output path fails before the run" *
    doctest::skip(!kHaveKitti)) {
    kuupvo::test::TempDir dir;
    kuupvo::test::RingName ring("summaryjson");
    const std::string config = write_config(dir, ring, "memq://", {{"loop", {{"threads", 1}}}});
    const std::string kitti = kuupvo::test::data_path("kitti-mini-straight");

    ChildProcess refused({built_program("kuupvod"), "--config", config, "--replay", kitti, "--summary-json",
                          dir.file("missing-folder/summary.json")},
                         dir.file("refused.out"), dir.file("refused.err"));
    const auto refused_code = refused.wait_exit(60.0);
    REQUIRE(refused_code.has_value());
    CHECK(*refused_code == 1);
    const std::string why = read_text(dir.file("refused.err"));
    CHECK_MESSAGE(
        why.find("cannot write " + dir.file("missing-folder/summary.json") + ": no folder") != std::string::npos, why);
    CHECK_FALSE(ring.exists());

    ChildProcess kuupvod({built_program("kuupvod"), "--config", config, "--replay", kitti, "--no-progress",
                          "--summary-json", dir.file("summary.json")},
                         dir.file("stdout"), dir.file("stderr"));
    const auto code = kuupvod.wait_exit(300.0);
    REQUIRE(code.has_value());
    CHECK(*code == 0);
    const std::string err = read_text(dir.file("stderr"));
    CHECK_MESSAGE(err.find("OpenCV's parallel loops use 1 thread(s) (loop.threads 1)") != std::string::npos, err);
    const auto summary = nlohmann::json::parse(read_text(dir.file("summary.json")));
    CHECK(summary["frames"] == kKittiFrames);
    CHECK(summary["loop"]["processed"] == kKittiFrames);
    CHECK(summary["loop"]["dropped"] == 0);  // fast pace waits for the VO
    CHECK(summary["tracking"]["with_pose"].get<int>() >= kKittiFrames - 1);
    CHECK(summary["latency_ms"]["count"] == kKittiFrames);
    const double total_mean = summary["stage_ms"]["total"]["mean"].get<double>();
    CHECK(total_mean > 0);
    CHECK(summary["stage_ms"]["total"]["p99"].get<double>() >= summary["stage_ms"]["total"]["median"].get<double>());
    // A frame's latency covers its processing, so the mean latency is at least the mean total.
    CHECK(summary["latency_ms"]["mean"].get<double>() >= total_mean);
    CHECK(summary["process"]["cpu_s"].get<double>() > 0);
    CHECK(summary["process"]["peak_rss_bytes"].get<long>() > 10 << 20);
    CHECK(read_text(dir.file("stdout")).find("kuupvod replay summary") != std::string::npos);
}
