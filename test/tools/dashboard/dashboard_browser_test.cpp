// kuupvo-dashboard in a real browser: Debian's Chromium, headless, loads the page while kuupvod replays
// kitti-mini-straight and publishes on LCM, all in a private network namespace. The test talks to Chromium over its
// DevTools protocol on a pipe (--remote-debugging-pipe: JSON messages, each ended by a NUL byte, on fds 3 and 4),
// reads from the page's own DOM that the pose count and the preview image update and that the trajectory is drawn,
// and saves a screenshot ($KUUPVO_BUILD/dashboard.png; the README shows one). Chromium comes from
// `tools/build/install-deps.sh --browser-test`; without it the test is skipped.
#include <doctest/doctest.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <thread>

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "test/support/child_process.hpp"
#include "test/support/data.hpp"
#include "test/support/network_namespace.hpp"
#include "test/support/ring_name.hpp"

namespace fs = std::filesystem;

namespace {
constexpr const char* kUrl = "udpm://239.255.76.67:7667?ttl=0";
constexpr const char* kDashboard = "127.0.0.1:18090";

std::optional<std::string> chromium_path() {
    for (const char* candidate : {"/usr/bin/chromium", "/usr/bin/chromium-browser"})
        if (access(candidate, X_OK) == 0) return std::string(candidate);
    return std::nullopt;
}

std::string base64_decode(const std::string& text) {
    static const std::string alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    unsigned bits = 0;
    int count = 0;
    for (const char c : text) {
        const auto at = alphabet.find(c);
        if (at == std::string::npos) continue;  // padding
        bits = (bits << 6) | static_cast<unsigned>(at);
        count += 6;
        if (count >= 8) {
            count -= 8;
            out.push_back(static_cast<char>((bits >> count) & 0xff));
        }
    }
    return out;
}

/// Chromium under the DevTools protocol on a pipe; it is killed with this object.
class Browser {
public:
    Browser(const std::string& chromium, const std::string& profile, const std::string& log) {
        int to_browser[2], from_browser[2];
        if (pipe(to_browser) != 0 || pipe(from_browser) != 0) throw std::runtime_error("no pipe for Chromium");
        pid_ = fork();
        if (pid_ < 0) throw std::runtime_error("cannot fork for Chromium");
        if (pid_ == 0) {
            // Chromium reads commands on fd 3 and writes replies on fd 4.
            const int log_fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
            if (log_fd < 0 || dup2(log_fd, STDOUT_FILENO) < 0 || dup2(log_fd, STDERR_FILENO) < 0) _exit(126);
            if (dup2(to_browser[0], 3) < 0 || dup2(from_browser[1], 4) < 0) _exit(126);
            const std::string profile_arg = "--user-data-dir=" + profile;
            execl(chromium.c_str(), chromium.c_str(), "--headless", "--no-sandbox", "--disable-gpu",
                  "--remote-debugging-pipe", "--no-first-run", "--window-size=1400,1000", profile_arg.c_str(),
                  "about:blank", static_cast<char*>(nullptr));
            _exit(127);
        }
        close(to_browser[0]);
        close(from_browser[1]);
        out_ = to_browser[1];
        in_ = from_browser[0];
    }
    ~Browser() {
        close(out_);
        close(in_);
        kill(pid_, SIGKILL);
        waitpid(pid_, nullptr, 0);
    }

    /// Sends a command (to the page's session once attached) and returns its result; an error reply, a closed
    /// pipe or 30 s without an answer throw.
    nlohmann::json call(const std::string& method, const nlohmann::json& params = nlohmann::json::object(),
                        bool to_page = true) {
        nlohmann::json message = {{"id", ++last_id_}, {"method", method}, {"params", params}};
        if (to_page && !session_.empty()) message["sessionId"] = session_;
        const std::string text = message.dump() + '\0';
        if (write(out_, text.data(), text.size()) != static_cast<ssize_t>(text.size()))
            throw std::runtime_error("cannot write to Chromium's DevTools pipe");
        while (true) {
            const nlohmann::json reply = next_message();
            if (!reply.contains("id") || reply["id"] != last_id_) continue;  // events, and others' replies
            if (reply.contains("error")) throw std::runtime_error(method + ": " + reply["error"].dump());
            return reply.value("result", nlohmann::json::object());
        }
    }
    /// Opens `url` in a new page and attaches to it.
    void open_page(const std::string& url) {
        const nlohmann::json target = call("Target.createTarget", {{"url", url}}, false);
        const nlohmann::json attached =
            call("Target.attachToTarget", {{"targetId", target["targetId"]}, {"flatten", true}}, false);
        session_ = attached["sessionId"].get<std::string>();
    }
    /// The value of a JavaScript expression in the page.
    nlohmann::json evaluate(const std::string& expression) {
        const nlohmann::json result = call("Runtime.evaluate", {{"expression", expression}, {"returnByValue", true}});
        const auto value = result.find("result");
        return value == result.end() ? nlohmann::json() : value->value("value", nlohmann::json());
    }

private:
    nlohmann::json next_message() {
        while (true) {
            const auto end = buffer_.find('\0');
            if (end != std::string::npos) {
                const std::string text = buffer_.substr(0, end);
                buffer_.erase(0, end + 1);
                return nlohmann::json::parse(text);
            }
            pollfd ready{in_, POLLIN, 0};
            if (poll(&ready, 1, 30'000) != 1) throw std::runtime_error("Chromium did not answer within 30 s");
            char chunk[65536];
            const ssize_t n = read(in_, chunk, sizeof chunk);
            if (n <= 0) throw std::runtime_error("Chromium closed its DevTools pipe");
            buffer_.append(chunk, static_cast<std::size_t>(n));
        }
    }

    pid_t pid_ = -1;
    int out_ = -1, in_ = -1;
    int last_id_ = 0;
    std::string session_;
    std::string buffer_;
};

struct PageReadings {
    int poses = 0, previews_loaded = 0, track_drawn = 0;
    std::string state;
};

PageReadings read_page(Browser& browser) {
    const nlohmann::json v = browser.evaluate(
        "JSON.stringify({poses: Number(document.body.dataset.poses) || 0, previews: "
        "Number(document.body.dataset.previewsLoaded) || 0, track: Number(document.body.dataset.trackDrawn) || 0, "
        "state: document.getElementById('state').textContent})");
    if (!v.is_string()) return {};
    const nlohmann::json j = nlohmann::json::parse(v.get<std::string>());
    return {j["poses"].get<int>(), j["previews"].get<int>(), j["track"].get<int>(), j["state"].get<std::string>()};
}

/// The sanitizer build (make sanitize-test) runs kuupvod and the dashboard several times slower, and the page then
/// never caught up within the test's time; the dashboard's own code is covered there by its server tests.
constexpr bool kSanitizerBuild =
#if defined(__SANITIZE_ADDRESS__)
    true;
#else
    false;
#endif
}  // namespace

TEST_CASE(
    "dashboard in Chromium: the pose count and the preview update and the trajectory is drawn, while a "
    "replay publishes [skipped without Chromium (install-deps.sh --browser-test) or unshare -n, and in the "
    "sanitizer build]" *
    doctest::skip(kSanitizerBuild || !chromium_path() || !kuupvo::test::has_data("kitti-mini-straight") ||
                  !kuupvo::test::can_make_network_namespace())) {
    const auto started = std::chrono::steady_clock::now();
    kuupvo::test::TempDir dir;
    kuupvo::test::RingName ring("browser");
    nlohmann::json config =
        nlohmann::json::parse(kuupvo::test::read_text(kuupvo::test::source_path("config/kitti.json")));
    config["frame_ring"]["name"] = ring.name;
    config["lcm"]["url"] = kUrl;
    config["lcm"]["status_hz"] = 4.0;
    config["preview"] = {{"enabled", true}, {"rate_hz", 4.0}, {"width", 640}};
    kuupvo::test::write_file(dir.file("kuupvod.json"), config.dump(2));
    const char* build = std::getenv("KUUPVO_BUILD");
    const std::string screenshot = (fs::path(build ? build : "build") / "dashboard.png").string();
    const std::string readings = dir.file("readings");

    // The child: a network namespace of its own, the dashboard, Chromium on its page, then the replay.
    const pid_t child = fork();
    REQUIRE(child >= 0);
    if (child == 0) {
        if (!kuupvo::test::enter_private_multicast_namespace()) _exit(10);
        std::ofstream out(readings);
        try {
            kuupvo::test::ChildProcess dashboard({kuupvo::test::built_program("kuupvo-dashboard"), "--listen",
                                                  kDashboard, "--lcm-url", kUrl},
                                                 dir.file("dashboard.out"), dir.file("dashboard.err"));
            Browser browser(*chromium_path(), dir.file("profile"), dir.file("chromium.log"));
            std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the dashboard binds its port
            browser.open_page(std::string("http://") + kDashboard + "/");
            // Until the page's script has run (it sets the counters it keeps in the body's data attributes).
            // A page still being created has no JavaScript context yet (seen with the slower sanitizer build):
            // that reads as not loaded, any other error stays one.
            const auto loaded = [&] {
                try {
                    return browser.evaluate("document.readyState === 'complete' && 'poses' in document.body.dataset") ==
                           true;
                } catch (const std::runtime_error& e) {
                    if (std::string(e.what()).find("Cannot find default execution context") != std::string::npos)
                        return false;
                    throw;
                }
            };
            for (int tries = 0; tries < 100 && !loaded(); ++tries)
                std::this_thread::sleep_for(std::chrono::milliseconds(100));
            const PageReadings before = read_page(browser);
            out << "before " << before.poses << " " << before.previews_loaded << " " << before.track_drawn << "\n";
            kuupvo::test::ChildProcess kuupvod(
                {kuupvo::test::built_program("kuupvod"), "--config", dir.file("kuupvod.json"), "--replay",
                 kuupvo::test::data_path("kitti-mini-straight"), "--pace", "realtime", "--no-progress"},
                dir.file("kuupvod.out"), dir.file("kuupvod.err"));
            // Readings twice a second until the page shows kuupvod's last status (51 frames at 10 Hz: about 5 s).
            PageReadings page;
            int first_poses = -1, first_previews = -1;
            std::optional<int> exit_code;
            for (int tries = 0; tries < 120; ++tries) {
                std::this_thread::sleep_for(std::chrono::milliseconds(500));
                page = read_page(browser);
                if (first_poses < 0 && page.poses > 0) {
                    first_poses = page.poses;
                    first_previews = page.previews_loaded;
                }
                if (!exit_code) exit_code = kuupvod.wait_exit(0);
                if (exit_code && page.state == "stopped") break;
            }
            out << "first " << first_poses << " " << first_previews << "\n";
            out << "after " << page.poses << " " << page.previews_loaded << " " << page.track_drawn << " " << page.state
                << "\n";
            const nlohmann::json shot = browser.call("Page.captureScreenshot", {{"format", "png"}});
            std::ofstream(screenshot, std::ios::binary) << base64_decode(shot.value("data", ""));
            out << "exit " << exit_code.value_or(-1) << "\n";
            out.close();  // _exit() flushes nothing
        } catch (const std::exception& error) {
            out << "error " << error.what() << "\n";
            out.close();
            _exit(20);
        }
        _exit(0);
    }
    int status = 0;
    REQUIRE(waitpid(child, &status, 0) == child);
    REQUIRE(WIFEXITED(status));
    REQUIRE_MESSAGE(WEXITSTATUS(status) == 0,
                    "10: no namespace or multicast route; 20: ", kuupvo::test::read_text(readings),
                    kuupvo::test::read_text(dir.file("chromium.log")));

    INFO("the page's readings: ", kuupvo::test::read_text(readings));
    std::istringstream lines(kuupvo::test::read_text(readings));
    std::vector<int> before(3), first(2), after(3);
    std::string word, state;
    int exit_code = -1;
    lines >> word >> before[0] >> before[1] >> before[2];
    lines >> word >> first[0] >> first[1];
    lines >> word >> after[0] >> after[1] >> after[2] >> state;
    lines >> word >> exit_code;
    CHECK_MESSAGE(exit_code == 0, kuupvo::test::read_text(dir.file("kuupvod.err")));
    // Before the replay the page has nothing; it then counts every pose of the replay's 51 frames, shows previews
    // one after another, and draws the trajectory.
    CHECK(before == std::vector<int>{0, 0, 0});
    const std::string summary = kuupvo::test::read_text(dir.file("kuupvod.out"));
    long captured = 0, processed = -1;
    const auto loop = summary.find("  loop ");
    REQUIRE(loop != std::string::npos);
    REQUIRE(std::sscanf(summary.c_str() + loop, " loop %ld captured = %ld processed", &captured, &processed) == 2);
    CHECK(state == "stopped");
    CHECK(after[0] == processed);
    CHECK(after[0] > first[0]);
    CHECK(after[1] >= 3);
    CHECK(after[1] > first[1]);
    CHECK(after[2] > 20);
    CHECK(fs::file_size(screenshot) > 20'000);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    MESSAGE("Chromium saw ", after[0], " poses, ", after[1], " previews, ", after[2], " trajectory points (state ",
            state, "); screenshot ", screenshot, "; the test took ", seconds, " s");
}
