#include <doctest/doctest.h>

#include <thread>

#include <httplib.h>

#include "common/clock.hpp"
#include "test/support/data.hpp"
#include "tools/dashboard/dashboard_server.hpp"

namespace dashboard = kuupvo::dashboard;

namespace {
/// The dashboard's server on a free port of 127.0.0.1, serving the source tree's page, until the fixture ends.
struct RunningServer {
    kuupvo::FakeClock clock;
    dashboard::DashboardState state;
    std::unique_ptr<dashboard::DashboardServer> server;
    int port = 0;
    std::thread thread;

    RunningServer() {
        auto page = dashboard::read_page_files(kuupvo::test::source_path("tools/dashboard/page"));
        REQUIRE(page.ok());
        server = std::make_unique<dashboard::DashboardServer>(state, std::move(*page), clock);
        auto bound = server->bind("127.0.0.1", 0);
        REQUIRE(bound.ok());
        port = *bound;
        thread = std::thread([this] { server->serve(); });
    }
    ~RunningServer() {
        server->stop();
        thread.join();
    }
    httplib::Client client() const { return httplib::Client("127.0.0.1", port); }
};
}  // namespace

TEST_CASE("dashboard server: the page and the read-only API; bad paths, bad queries and writes get a 4xx") {
    RunningServer running;
    httplib::Client client = running.client();

    auto page = client.Get("/");
    REQUIRE(page);
    CHECK(page->status == 200);
    CHECK(page->get_header_value("Content-Type") == "text/html; charset=utf-8");
    CHECK(page->body.find("/dashboard.js") != std::string::npos);
    // Offline: the page loads nothing from anywhere but this server.
    CHECK(page->body.find("http") == std::string::npos);
    auto script = client.Get("/dashboard.js");
    REQUIRE(script);
    CHECK(script->status == 200);
    CHECK(script->body.find("EventSource") != std::string::npos);

    for (const char* bad : {"/nope", "/index.html/../../etc/passwd", "/api", "/api/state/extra"}) {
        auto reply = client.Get(bad);
        REQUIRE(reply);
        CHECK_MESSAGE(reply->status == 404, bad);
    }
    auto not_a_count = client.Get("/api/track?from=abc");
    REQUIRE(not_a_count);
    CHECK(not_a_count->status == 400);
    CHECK(not_a_count->body == "from: 'abc' is not a count of points\n");
    auto negative = client.Get("/api/track?from=-1");
    REQUIRE(negative);
    CHECK(negative->status == 400);
    auto unknown = client.Get("/api/track?from=1&limit=2");
    REQUIRE(unknown);
    CHECK(unknown->status == 400);
    CHECK(unknown->body == "unknown query parameter 'limit'\n");
    auto write = client.Post("/api/state", "{}", "application/json");
    REQUIRE(write);
    CHECK(write->status == 405);
    CHECK(write->get_header_value("Allow") == "GET, HEAD");
    auto remove = client.Delete("/");
    REQUIRE(remove);
    CHECK(remove->status == 405);

    auto no_preview = client.Get("/api/preview.jpg");
    REQUIRE(no_preview);
    CHECK(no_preview->status == 404);
    bot_core::image_t image{};
    image.pixelformat = bot_core::image_t::PIXEL_FORMAT_MJPEG;
    image.data = {0xff, 0xd8, 0xff, 0xd9};
    image.size = 4;
    running.state.add_preview(image, running.clock.now());
    auto preview = client.Get("/api/preview.jpg?n=1");
    REQUIRE(preview);
    CHECK(preview->status == 200);
    CHECK(preview->get_header_value("Content-Type") == "image/jpeg");
    CHECK(preview->body == "\xff\xd8\xff\xd9");

    kuupvo::pose_t pose{};
    pose.frame_sequence = 7;
    pose.tracking_state = kuupvo::pose_t::STATE_TRACKING;
    pose.position[0] = 1.5;
    running.state.add_pose(pose, running.clock.now());
    running.clock.advance_ns(4'000'000'000);
    auto state = client.Get("/api/state");
    REQUIRE(state);
    CHECK(state->status == 200);
    const nlohmann::json j = nlohmann::json::parse(state->body);
    CHECK(j["pose"]["sequence"] == 7);
    CHECK(j["age_s"]["pose"].get<double>() == doctest::Approx(4.0));
    auto track = client.Get("/api/track?from=0");
    REQUIRE(track);
    CHECK(nlohmann::json::parse(track->body)["points"] == nlohmann::json::parse("[[1.5, 0.0]]"));
}

TEST_CASE("dashboard server: the event stream sends the state as Server-Sent Events") {
    RunningServer running;
    kuupvo::pose_t pose{};
    pose.frame_sequence = 3;
    running.state.add_pose(pose, running.clock.now());
    httplib::Client client = running.client();
    std::string received;
    auto reply = client.Get("/api/events", [&](const char* data, std::size_t length) {
        received.append(data, length);
        return received.find("\n\n") == std::string::npos;  // one whole event, then hang up
    });
    REQUIRE(received.rfind("event: state\ndata: ", 0) == 0);
    const std::string data = received.substr(19, received.find("\n\n") - 19);
    CHECK(nlohmann::json::parse(data)["pose"]["sequence"] == 3);
}
