// The annotated preview end to end: kuupvod replaying kitti-mini-straight publishes VO_PREVIEW over LCM multicast
// in a private network namespace, and what arrives is a JPEG of the configured width.
#include <doctest/doctest.h>

#include <fstream>
#include <sstream>

#include <sys/wait.h>
#include <unistd.h>

#include <lcm/lcm-cpp.hpp>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "ipc/lcm_publisher/bot_core_image.hpp"
#include "ipc/lcm_subscriber/message_subscription.hpp"
#include "kuupvo/status_t.hpp"
#include "test/support/child_process.hpp"
#include "test/support/data.hpp"
#include "test/support/network_namespace.hpp"
#include "test/support/ring_name.hpp"

namespace {
constexpr const char* kUrl = "udpm://239.255.76.67:7667?ttl=0";
constexpr int kPreviewWidth = 320;

}  // namespace

TEST_CASE(
    "preview: VO_PREVIEW carries JPEGs of preview.width over LCM multicast in a private network namespace "
    "[skipped unless this process may unshare -n, e.g. as root]" *
    doctest::skip(!kuupvo::test::has_data("kitti-mini-straight") || !kuupvo::test::can_make_network_namespace())) {
    kuupvo::test::TempDir dir;
    kuupvo::test::RingName ring("preview");
    nlohmann::json config =
        nlohmann::json::parse(kuupvo::test::read_text(kuupvo::test::source_path("config/kitti.json")));
    config["frame_ring"]["name"] = ring.name;
    config["lcm"]["url"] = kUrl;
    config["preview"] = {{"enabled", true}, {"rate_hz", 10.0}, {"width", kPreviewWidth}, {"jpeg_quality", 60}};
    kuupvo::test::write_file(dir.file("kuupvod.json"), config.dump(2));
    const std::string received = dir.file("received");

    const pid_t child = fork();
    REQUIRE(child >= 0);
    if (child == 0) {
        if (!kuupvo::test::enter_private_multicast_namespace()) _exit(10);
        lcm::LCM lcm(kUrl);
        if (!lcm.good()) _exit(11);
        {
            std::ofstream out(received);
            bool stopping = false;
            // Each preview's declared and decoded size, and the counts of the last status.
            kuupvo::ipc::MessageSubscription<bot_core::image_t> previews(
                lcm, "VO_PREVIEW", [&](const bot_core::image_t& image) {
                    const cv::Mat decoded = cv::imdecode(image.data, cv::IMREAD_COLOR);
                    out << "preview " << image.width << " " << image.pixelformat << " " << decoded.cols << " "
                        << decoded.rows << " " << image.height << "\n";
                });
            kuupvo::ipc::MessageSubscription<kuupvo::status_t> statuses(
                lcm, "VO_STATUS", [&](const kuupvo::status_t& s) {
                    if (s.state != kuupvo::status_t::STATE_STOPPING) return;
                    out << "stopping " << s.previews_published << " " << s.previews_dropped << "\n";
                    stopping = true;
                });
            kuupvo::test::ChildProcess kuupvod(
                {kuupvo::test::built_program("kuupvod"), "--config", dir.file("kuupvod.json"), "--replay",
                 kuupvo::test::data_path("kitti-mini-straight"), "--pace", "realtime", "--no-progress"},
                dir.file("stdout"), dir.file("stderr"));
            int exit_code = -1;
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

    int previews = 0, published = -1, dropped = -1, exit_code = -1;
    std::istringstream lines(kuupvo::test::read_text(received));
    for (std::string kind; lines >> kind;) {
        if (kind == "preview") {
            int width = 0, format = 0, decoded_cols = 0, decoded_rows = 0, height = 0;
            lines >> width >> format >> decoded_cols >> decoded_rows >> height;
            CHECK(width == kPreviewWidth);
            CHECK(format == bot_core::image_t::PIXEL_FORMAT_MJPEG);
            CHECK(decoded_cols == kPreviewWidth);
            CHECK(decoded_rows == height);
            CHECK(height > kPreviewWidth / 4);  // the frame scaled alike (KITTI's 3.3:1) and the text strip
            ++previews;
        } else if (kind == "stopping") {
            lines >> published >> dropped;
        } else if (kind == "exit") {
            lines >> exit_code;
        }
    }
    const std::string err = kuupvo::test::read_text(dir.file("stderr"));
    CHECK_MESSAGE(exit_code == 0, err);
    // 51 frames at 10 Hz: about 5 s, so at most about 50 previews at 10 Hz, and every one published arrived.
    CHECK(previews >= 5);
    CHECK(published == previews);
    CHECK(dropped >= 0);
    const std::string summary = kuupvo::test::read_text(dir.file("stdout"));
    CHECK(summary.find("  preview           " + std::to_string(published) + " published, " + std::to_string(dropped) +
                       " dropped") != std::string::npos);
    MESSAGE("kitti-mini-straight at realtime pace: ", previews, " previews received, ", dropped, " dropped");
}
