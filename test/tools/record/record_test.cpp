// kuupvo-record end to end: kuupvod drives a rendered sequence at realtime pace with LCM and wheel odometry in a
// private network namespace while kuupvo-record records it; the recording then replays --as-recorded to the live
// poses bit for bit, and plainly like the rendered original. Also: a recorder killed with SIGKILL mid-drive leaves a
// folder that replays, and a full disk (a small tmpfs) stops the recorder cleanly while the VO runs on.
#include <doctest/doctest.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <map>
#include <thread>

#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <lcm/lcm-cpp.hpp>
#include <nlohmann/json.hpp>

#include "capture/replay/wheel_odometry_file.hpp"
#include "kuupvo/pose_t.hpp"
#include "kuupvo/wheel_odometry_t.hpp"
#include "test/support/child_process.hpp"
#include "test/support/data.hpp"
#include "test/support/network_namespace.hpp"
#include "test/support/ring_name.hpp"

namespace fs = std::filesystem;
using kuupvo::test::built_program;
using kuupvo::test::ChildProcess;
using kuupvo::test::read_text;

namespace {
constexpr const char* kMulticastUrl = "udpm://239.255.76.67:7667?ttl=0";
constexpr int kFrames = 120;

/// A short rendered drive (320x180 fisheye at 40 Hz, 3 s), made once per test run.
const std::string& rendered_drive() {
    static kuupvo::test::TempDir dir;
    static const std::string path = [] {
        const std::string out = dir.file("drive");
        ChildProcess synth({built_program("kuupvo-synth"), "--frames", std::to_string(kFrames), "--fps", "40",
                            "--width", "320", "--height", "180", "--trajectory", "square", "--set",
                            "trajectory.side_m=0.6", "--out", out},
                           dir.file("synth.out"), dir.file("synth.err"));
        REQUIRE(synth.wait_exit(300.0) == std::optional<int>(0));
        return out;
    }();
    return path;
}

std::string write_config(const kuupvo::test::TempDir& dir, const std::string& name, const nlohmann::json& config) {
    const std::string file = dir.file(name);
    kuupvo::test::write_file(file, config.dump(2));
    return file;
}

/// The VO_POSE messages of an LCM log, in order.
std::vector<kuupvo::pose_t> logged_poses(const std::string& file) {
    std::vector<kuupvo::pose_t> out;
    lcm::LogFile log(file, "r");
    if (!log.good()) return out;
    while (const lcm::LogEvent* event = log.readNextEvent()) {
        kuupvo::pose_t pose{};
        if (event->channel == "VO_POSE" && pose.decode(event->data, 0, event->datalen) == event->datalen)
            out.push_back(pose);
    }
    return out;
}

/// Lines of a times.txt that are timestamps (not "# missing" comments).
int image_lines(const std::string& times_file) {
    std::istringstream lines(read_text(times_file));
    int n = 0;
    for (std::string line; std::getline(lines, line);) n += !line.empty() && line[0] != '#' ? 1 : 0;
    return n;
}

/// Runs kuupvod to its end; its stdout (the summary).
std::string run_kuupvod(const kuupvo::test::TempDir& dir, const std::string& tag, std::vector<std::string> argv) {
    argv.insert(argv.begin(), built_program("kuupvod"));
    argv.push_back("--no-progress");
    ChildProcess kuupvod(argv, dir.file(tag + ".out"), dir.file(tag + ".err"));
    const auto code = kuupvod.wait_exit(300.0);
    CHECK_MESSAGE(code == std::optional<int>(0), read_text(dir.file(tag + ".err")));
    return read_text(dir.file(tag + ".out"));
}

/// Publishes the drive's wheel readings on WHEEL_ODOMETRY at the pace of their timestamps from when kuupvod's ring
/// appears, as the rover's drive controller would, until `kuupvod` exits.
void publish_wheels_while(lcm::LCM& lcm, const std::string& drive, const kuupvo::test::RingName& ring,
                          ChildProcess& kuupvod) {
    auto readings = kuupvo::capture::read_wheel_odometry_file(fs::path(drive) / "wheel_odometry.txt");
    REQUIRE(readings.ok());
    while (!ring.exists() && !kuupvod.wait_exit(0.005)) {
    }
    const auto start = std::chrono::steady_clock::now();
    std::size_t next = 0;
    while (!kuupvod.wait_exit(0.005)) {
        const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        for (; next < readings->size() && (*readings)[next].time.seconds() <= elapsed; ++next) {
            kuupvo::wheel_odometry_t message{};
            message.utime = (*readings)[next].time.microseconds();
            message.distance_valid = true;
            message.distance_m = (*readings)[next].distance_m;
            lcm.publish("WHEEL_ODOMETRY", &message);
        }
    }
}
}  // namespace

TEST_CASE(
    "kuupvo-record: a live run recorded replays --as-recorded to the live poses bit for bit, plainly like the "
    "rendered original, and a recorder killed mid-drive leaves a replayable folder [skipped unless this process may "
    "unshare -n, e.g. as root]" *
    doctest::skip(!kuupvo::test::can_make_network_namespace())) {
    const std::string drive = rendered_drive();
    kuupvo::test::TempDir dir;
    kuupvo::test::RingName ring("record");
    const std::string recording = dir.file("recording");
    const std::string killed = dir.file("killed");
    // A budget the loop overruns, so that it sheds load and drops frames as a busy rover would: the decisions the
    // exact replay must repeat.
    const std::string live_config = write_config(
        dir, "live.json",
        {{"frame_ring", {{"name", ring.name}}},
         {"lcm", {{"url", kMulticastUrl}}},
         {"wheel_odometry", {{"source", "lcm"}}},
         {"loop",
          {{"budget_ms", 4},
           {"load_shedding", {{"enabled", true}, {"overruns_to_raise", 2}, {"slack_frames_to_lower", 4}}}}}});

    const pid_t child = fork();
    REQUIRE(child >= 0);
    if (child == 0) {
        if (!kuupvo::test::enter_private_multicast_namespace()) _exit(10);
        lcm::LCM lcm(kMulticastUrl);
        if (!lcm.good()) _exit(11);
        // Both recorders start before kuupvod and wait for its ring.
        ChildProcess recorder({built_program("kuupvo-record"), "--ring", ring.name, "--out", recording, "--lcm-url",
                               kMulticastUrl, "--min-free-mb", "1"},
                              dir.file("record.out"), dir.file("record.err"));
        ChildProcess doomed({built_program("kuupvo-record"), "--ring", ring.name, "--out", killed, "--lcm-url",
                             kMulticastUrl, "--min-free-mb", "1"},
                            dir.file("killed.out"), dir.file("killed.err"));
        std::this_thread::sleep_for(std::chrono::milliseconds(300));
        ChildProcess kuupvod({built_program("kuupvod"), "--config", live_config, "--replay", drive, "--pace",
                              "realtime", "--no-progress"},
                             dir.file("live.out"), dir.file("live.err"));
        // Killed a third into the drive, however slow this machine.
        std::thread killer([&] {
            for (int waited = 0; waited < 6000 && image_lines(killed + "/times.txt") < kFrames / 3; ++waited)
                std::this_thread::sleep_for(std::chrono::milliseconds(10));
            doomed.send(SIGKILL);
        });
        publish_wheels_while(lcm, drive, ring, kuupvod);
        killer.join();
        std::this_thread::sleep_for(std::chrono::milliseconds(500));  // the last messages reach the recorder
        recorder.send(SIGINT);
        const int recorder_code = recorder.wait_exit(30.0).value_or(-1);
        _exit(recorder_code == 0 && kuupvod.wait_exit(0) == std::optional<int>(0) ? 0 : 12);
    }
    int status = 0;
    REQUIRE(waitpid(child, &status, 0) == child);
    REQUIRE(WIFEXITED(status));
    REQUIRE_MESSAGE(WEXITSTATUS(status) == 0, "10: no namespace; 11: no LCM; 12: kuupvod or the recorder failed\n",
                    read_text(dir.file("live.err")), read_text(dir.file("record.err")));

    const std::string record_log = read_text(dir.file("record.err"));
    INFO(record_log);
    for (const char* file :
         {"image_0", "times.txt", "index.txt", "camera.json", "kuupvod.json", "wheel_odometry.txt", "vo.lcmlog"})
        CHECK_MESSAGE(fs::exists(fs::path(recording) / file), file);
    const std::vector<kuupvo::pose_t> live = logged_poses(recording + "/vo.lcmlog");
    const std::string live_summary = read_text(dir.file("live.out"));
    MESSAGE("live: ", live.size(), " poses; ", live_summary.substr(live_summary.find("  loop ")).substr(0, 90));
    REQUIRE(live.size() > 10);

    {  // replayed --as-recorded: every live pose, bit for bit
        const std::string replay_log = dir.file("as-recorded.lcmlog");
        const std::string config = write_config(dir, "replay.json",
                                                {{"frame_ring", {{"name", ring.name}}},
                                                 {"lcm", {{"url", "file://" + replay_log + "?mode=w"}}}});
        run_kuupvod(dir, "as-recorded", {"--config", config, "--replay", recording, "--as-recorded"});
        const std::vector<kuupvo::pose_t> replayed = logged_poses(replay_log);
        REQUIRE(replayed.size() == live.size());
        int differing = 0;
        for (std::size_t i = 0; i < live.size(); ++i) {
            const kuupvo::pose_t& a = live[i];
            const kuupvo::pose_t& b = replayed[i];
            const bool same = a.frame_sequence == b.frame_sequence && a.capture_time_us == b.capture_time_us &&
                              std::memcmp(a.position, b.position, sizeof a.position) == 0 &&
                              std::memcmp(a.orientation, b.orientation, sizeof a.orientation) == 0 &&
                              a.tracking_state == b.tracking_state && a.scale_is_metric == b.scale_is_metric &&
                              a.reset_counter == b.reset_counter && a.is_keyframe == b.is_keyframe &&
                              a.inlier_count == b.inlier_count && a.quality == b.quality;
            if (!same && differing++ == 0)
                MESSAGE("first difference at frame ", a.frame_sequence, " (replayed: ", b.frame_sequence, ")");
        }
        CHECK(differing == 0);
    }

    {  // replayed plainly: the same poses as a replay of the rendered original
        run_kuupvod(
            dir, "original",
            {"--replay", drive, "--trajectory", dir.file("original.tum"), "--config",
             write_config(dir, "plain.json", {{"lcm", {{"enabled", false}}}, {"frame_ring", {{"name", ring.name}}}})});
        run_kuupvod(dir, "recorded",
                    {"--replay", recording, "--trajectory", dir.file("recorded.tum"), "--config",
                     dir.file("plain.json")});
        CHECK(image_lines(recording + "/times.txt") == kFrames);  // the recorder missed none
        const std::string original = read_text(dir.file("original.tum"));
        CHECK(!original.empty());
        CHECK(read_text(dir.file("recorded.tum")) == original);
    }

    {  // killed with SIGKILL mid-drive: the folder replays up to the last frame written
        const int frames = image_lines(killed + "/times.txt");
        MESSAGE("the killed recorder wrote ", frames, " frames");
        REQUIRE(frames > 5);
        CHECK(frames < kFrames);
        const std::string summary = run_kuupvod(
            dir, "killed-replay",
            {"--replay", killed, "--config",
             write_config(dir, "plain2.json", {{"lcm", {{"enabled", false}}}, {"frame_ring", {{"name", ring.name}}}})});
        CHECK_MESSAGE(summary.find(std::to_string(frames) + " captured = " + std::to_string(frames) + " processed") !=
                          std::string::npos,
                      summary);
    }
}

TEST_CASE(
    "kuupvo-record: a full disk stops the recorder cleanly with a clear message while kuupvod runs on [skipped "
    "unless root, which may mount a small tmpfs]" *
    doctest::skip(geteuid() != 0)) {
    const std::string drive = rendered_drive();
    kuupvo::test::TempDir dir;
    kuupvo::test::RingName ring("fulldisk");
    const std::string disk = dir.file("disk");
    fs::create_directories(disk);
    REQUIRE_MESSAGE(::mount("tmpfs", disk.c_str(), "tmpfs", 0, "size=2m") == 0, std::strerror(errno));
    struct Unmount {
        std::string path;
        ~Unmount() { ::umount2(path.c_str(), MNT_DETACH); }
    } unmount{disk};

    ChildProcess recorder({built_program("kuupvo-record"), "--ring", ring.name, "--out", disk + "/recording",
                           "--lcm-url", "memq://", "--min-free-mb", "0.5"},
                          dir.file("record.out"), dir.file("record.err"));
    const std::string config =
        write_config(dir, "kuupvod.json", {{"frame_ring", {{"name", ring.name}}}, {"lcm", {{"enabled", false}}}});
    // Realtime pace, so that the recorder sees the frames; the loop's count shows whether the VO ran on.
    const std::string summary =
        run_kuupvod(dir, "kuupvod", {"--config", config, "--replay", drive, "--pace", "realtime"});
    const auto code = recorder.wait_exit(30.0);
    const std::string err = read_text(dir.file("record.err"));
    REQUIRE_MESSAGE(code.has_value(), err);
    CHECK_MESSAGE(*code == 3, err);
    CHECK_MESSAGE(err.find("MB free, less than --min-free-mb 0.5") != std::string::npos, err);
    CHECK(err.find("kuupvo-record: stopped: the disk is nearly full") != std::string::npos);
    const int frames = image_lines(disk + "/recording/times.txt");
    CHECK(frames > 5);
    CHECK(frames < kFrames);
    CHECK_MESSAGE(summary.find(std::to_string(kFrames) + " captured = ") != std::string::npos, summary);
}

TEST_CASE("kuupvo-record.service: `systemd-analyze verify` has nothing to say and the exposure is 2.0 or less" *
          doctest::skip(std::system("command -v systemd-analyze >/dev/null 2>&1") != 0)) {
    kuupvo::test::TempDir dir;
    std::string unit = read_text(kuupvo::test::source_path("systemd/kuupvo-record.service.in"));
    const char* build = std::getenv("KUUPVO_BUILD");
    const std::string bindir = fs::absolute(fs::path(build ? build : "build") / "bin").string();
    for (auto at = unit.find("@bindir@"); at != std::string::npos; at = unit.find("@bindir@", at))
        unit.replace(at, 8, bindir);
    const std::string file = dir.file("kuupvo-record.service");
    kuupvo::test::write_file(file, unit);
    const auto output_of = [](const std::string& command) {
        std::string out;
        FILE* pipe = popen((command + " 2>&1").c_str(), "r");
        REQUIRE(pipe);
        char buffer[4096];
        while (std::fgets(buffer, sizeof buffer, pipe)) out += buffer;
        pclose(pipe);
        return out;
    };
    CHECK(output_of("systemd-analyze verify '" + file + "'") == "");
    const std::string report = output_of("systemd-analyze security --offline=yes '" + file + "'");
    const std::string label = "Overall exposure level for kuupvo-record.service: ";
    const auto at = report.find(label);
    REQUIRE_MESSAGE(at != std::string::npos, report);
    CHECK(std::strtod(report.c_str() + at + label.size(), nullptr) <= 2.0);
}
