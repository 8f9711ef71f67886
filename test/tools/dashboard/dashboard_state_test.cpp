#include <doctest/doctest.h>

#include "tools/dashboard/dashboard_state.hpp"

namespace dashboard = kuupvo::dashboard;
using kuupvo::Timestamp;

namespace {
kuupvo::pose_t pose_at(std::int64_t sequence, double x, double z, std::int32_t resets = 0) {
    kuupvo::pose_t pose{};
    pose.frame_sequence = sequence;
    pose.position[0] = x;
    pose.position[2] = z;
    pose.tracking_state = kuupvo::pose_t::STATE_TRACKING;
    pose.reset_counter = resets;
    return pose;
}
Timestamp at_s(double s) { return Timestamp::from_ns(static_cast<std::int64_t>(s * 1e9)); }
}  // namespace

TEST_CASE("dashboard state: the trajectory from above, its start, current pose and resets, and each channel's age") {
    dashboard::DashboardState state;
    kuupvo::pose_t initialising = pose_at(0, 9, 9);
    initialising.tracking_state = kuupvo::pose_t::STATE_INITIALISING;
    state.add_pose(initialising, at_s(1));  // no position yet: not drawn
    state.add_pose(pose_at(1, 0, 0), at_s(1.05));
    state.add_pose(pose_at(2, 0.5, 1.0), at_s(1.1));
    state.add_pose(pose_at(3, 0.5, 2.0, 1), at_s(1.15));  // the first pose after a firewall reset

    const nlohmann::json j = state.state_json(at_s(2.15), false);
    CHECK(j["poses"] == 4);
    CHECK(j["pose"]["sequence"] == 3);
    CHECK(j["track"]["size"] == 3);
    CHECK(j["track"]["start"] == nlohmann::json::array({0.0, 0.0}));
    CHECK(j["track"]["current"] == nlohmann::json::array({0.5, 2.0}));
    CHECK(j["track"]["resets"] == nlohmann::json::parse("[[0.5, 2.0]]"));
    CHECK(j["age_s"]["pose"].get<double>() == doctest::Approx(1.0));
    CHECK(j["age_s"]["status"].is_null());
    CHECK_FALSE(j.contains("history"));

    const nlohmann::json part = state.track_json(1);
    CHECK(part["from"] == 1);
    CHECK(part["points"] == nlohmann::json::parse("[[0.5, 1.0], [0.5, 2.0]]"));
    CHECK(state.track_json(10)["points"].empty());

    // A sequence that starts again is a restarted kuupvod: a new trajectory, a new generation.
    const auto generation = j["track"]["generation"].get<std::uint64_t>();
    state.add_pose(pose_at(0, 5, 5), at_s(3));
    const nlohmann::json restarted = state.state_json(at_s(3), false);
    CHECK(restarted["track"]["size"] == 1);
    CHECK(restarted["track"]["generation"].get<std::uint64_t>() == generation + 1);
    CHECK(restarted["track"]["resets"].empty());
}

TEST_CASE("dashboard state: memory stays bounded however long the page is left open") {
    dashboard::DashboardState state;
    kuupvo::status_t status{};
    for (std::size_t i = 0; i < dashboard::kHistoryLength + 100; ++i) {
        status.inlier_count = static_cast<std::int32_t>(i);
        state.add_status(status, at_s(static_cast<double>(i)));
    }
    const nlohmann::json history = state.state_json(at_s(1000), true)["history"];
    REQUIRE(history.size() == dashboard::kHistoryLength);
    CHECK(history.front()["inliers"] == 100);  // the oldest went first
    CHECK(history.back()["inliers"] == static_cast<int>(dashboard::kHistoryLength + 99));
    CHECK(history.back()["t"].get<double>() == doctest::Approx(-301.0));

    for (std::size_t i = 0; i <= dashboard::kMaxTrackPoints; ++i)
        state.add_pose(pose_at(static_cast<std::int64_t>(i), static_cast<double>(i), 0), at_s(1));
    const nlohmann::json track = state.state_json(at_s(1), false)["track"];
    CHECK(track["size"].get<std::size_t>() == dashboard::kMaxTrackPoints / 2 + 1);
    // The newest point is kept when the track is thinned, and the page is told to fetch it anew.
    CHECK(track["current"][0].get<double>() == static_cast<double>(dashboard::kMaxTrackPoints));
    CHECK(track["generation"].get<std::uint64_t>() == 1);
}

TEST_CASE("dashboard state: the newest JPEG preview, counted; other pixel formats are not shown") {
    dashboard::DashboardState state;
    CHECK(state.preview_jpeg().first == 0);
    bot_core::image_t image{};
    image.pixelformat = bot_core::image_t::PIXEL_FORMAT_MJPEG;
    image.width = 640;
    image.height = 400;
    image.data = {0xff, 0xd8, 0xff, 0xd9};
    image.size = 4;
    const std::uint64_t before = state.version();
    state.add_preview(image, at_s(1));
    CHECK(state.version() > before);
    CHECK(state.preview_jpeg() == std::pair<std::uint64_t, std::string>{1, "\xff\xd8\xff\xd9"});
    image.pixelformat = 1497715271;  // libbot's GRAY
    state.add_preview(image, at_s(2));
    CHECK(state.preview_jpeg().first == 1);
    const nlohmann::json j = state.state_json(at_s(3), false);
    CHECK(j["preview"]["width"] == 640);
    CHECK(j["age_s"]["preview"].get<double>() == doctest::Approx(2.0));
}
