#include <doctest/doctest.h>

#include <cstdlib>
#include <string>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

#include "common/config/json_visitors.hpp"
#include "ipc/lcm_publisher/lcm_publisher.hpp"
#include "test/support/network_namespace.hpp"

using kuupvo::ipc::LcmConfig;
using kuupvo::ipc::LcmPublisher;

namespace {

/// A unit quaternion (w x y z) of 0.3 rad about y.
const double kOrientation[4] = {0.98877107793604224, 0.0, 0.14943813247359922, 0.0};

kuupvo::pose_t sample_pose() {
    kuupvo::pose_t pose{};
    pose.capture_time_us = 1'700'000'123'456;
    pose.publish_time_us = 1'700'000'133'000;
    pose.frame_sequence = 4711;
    pose.position[0] = 1.5;
    pose.position[1] = -2.25;
    pose.position[2] = 3.0;
    for (int i = 0; i < 4; ++i) pose.orientation[i] = kOrientation[i];
    pose.tracking_state = kuupvo::pose_t::STATE_TRACKING;
    pose.scale_is_metric = true;
    pose.reset_counter = 2;
    pose.is_keyframe = true;
    pose.inlier_count = 321;
    pose.quality = 0.75f;
    return pose;
}

kuupvo::status_t sample_status() {
    kuupvo::status_t status{};
    status.publish_time_us = 1'700'000'500'000;
    status.state = kuupvo::status_t::STATE_TRACKING;
    status.frames_captured = 1000;
    status.frames_processed = 940;
    status.frames_dropped = 60;
    status.overruns = 12;
    status.loop_budget_ms = 50;
    status.preprocess_ms = 1.5f;
    status.features_ms = 12.0f;
    status.matching_ms = 4.0f;
    status.motion_ms = 6.5f;
    status.total_ms = 24.0f;
    status.feature_count = 1500;
    status.inlier_count = 300;
    status.keyframes = 42;
    status.last_keyframe_rule = "parallax";
    status.load_shedding_level = 1;
    status.cpu_percent = 87.5f;
    status.rss_bytes = 123456789;
    status.message = "tracking at 18.8 fps";
    status.scale_is_metric = true;
    status.metres_per_vo_unit = 0.0408;
    status.scale_relative_sigma = 0.0095f;
    status.scale_source = kuupvo::status_t::SCALE_SOURCE_FUSED;
    status.scale_height_measurements = 10;
    status.scale_wheel_measurements = 8;
    status.scale_held_s = 3.25f;
    status.slip_known = true;
    status.slip_ratio = 0.52f;
    status.slipping = true;
    return status;
}

/// Keeps every message of the channels it was subscribed to. It subscribes through LCM's C API: the C++ wrapper's
/// member-function callback (lcm-cpp-impl.hpp) trips UBSan in `make sanitize-test`.
struct Receiver {
    std::vector<kuupvo::pose_t> poses;
    std::vector<kuupvo::status_t> statuses;
    std::vector<bot_core::pose_t> bot_core_poses;
    LcmConfig config;

    template <class M>
    static void decode_into(const lcm_recv_buf_t* rbuf, std::vector<M>& out) {
        M message;
        if (message.decode(rbuf->data, 0, static_cast<int>(rbuf->data_size)) >= 0) out.push_back(message);
    }
    static void on_message(const lcm_recv_buf_t* rbuf, const char* channel, void* self) {
        Receiver& r = *static_cast<Receiver*>(self);
        if (channel == r.config.channels.pose) decode_into(rbuf, r.poses);
        if (channel == r.config.channels.status) decode_into(rbuf, r.statuses);
        if (channel == r.config.channels.bot_core_pose) decode_into(rbuf, r.bot_core_poses);
    }
    void subscribe(lcm::LCM& lcm, const LcmConfig& subscribed) {
        config = subscribed;
        for (const std::string* channel :
             {&config.channels.pose, &config.channels.status, &config.channels.bot_core_pose})
            lcm_subscribe(lcm.getUnderlyingLCM(), channel->c_str(), &Receiver::on_message, this);
    }
    /// Handles messages until `count` have arrived or 2 s passed without one.
    void wait_for(lcm::LCM& lcm, std::size_t count) {
        while (poses.size() + statuses.size() + bot_core_poses.size() < count)
            if (lcm.handleTimeout(2000) <= 0) break;
    }
};

/// Every field that went in came out; returns the first mismatch, or an empty string.
std::string compare_received(const Receiver& r, const kuupvo::status_t& status) {
    if (r.poses.size() != 1 || r.statuses.size() != 1 || r.bot_core_poses.size() != 1) return "message count";
    const kuupvo::pose_t& p = r.poses[0];
    const struct { double w, x, y, z; } q{kOrientation[0], kOrientation[1], kOrientation[2], kOrientation[3]};
    if (p.capture_time_us != 1'700'000'123'456 || p.publish_time_us != 1'700'000'133'000) return "pose times";
    if (p.frame_sequence != 4711) return "frame_sequence";
    if (p.position[0] != 1.5 || p.position[1] != -2.25 || p.position[2] != 3.0) return "position";
    if (p.orientation[0] != q.w || p.orientation[1] != q.x || p.orientation[2] != q.y || p.orientation[3] != q.z)
        return "orientation";
    if (p.tracking_state != kuupvo::pose_t::STATE_TRACKING || !p.scale_is_metric || p.reset_counter != 2 ||
        !p.is_keyframe || p.inlier_count != 321 || p.quality != 0.75f)
        return "pose flags";
    const bot_core::pose_t& b = r.bot_core_poses[0];
    if (b.utime != 1'700'000'123'456 || b.pos[0] != 1.5 || b.pos[1] != -2.25 || b.pos[2] != 3.0 ||
        b.orientation[0] != q.w || b.orientation[2] != q.y || b.vel[0] != 0 || b.accel[2] != 0)
        return "bot_core pose";
    const kuupvo::status_t& s = r.statuses[0];
    if (s.publish_time_us != 1'700'000'500'000 || s.state != kuupvo::status_t::STATE_TRACKING) return "status state";
    if (s.frames_captured != 1000 || s.frames_processed != 940 || s.frames_dropped != 60 || s.overruns != 12)
        return "status counters";
    if (s.loop_budget_ms != 50 || s.preprocess_ms != 1.5f || s.features_ms != 12.0f || s.matching_ms != 4.0f ||
        s.motion_ms != 6.5f || s.total_ms != 24.0f)
        return "status times";
    if (s.feature_count != 1500 || s.inlier_count != 300 || s.keyframes != 42 || s.last_keyframe_rule != "parallax" ||
        s.load_shedding_level != 1 || s.cpu_percent != 87.5f || s.rss_bytes != 123456789 || s.message != status.message)
        return "status details";
    if (!s.scale_is_metric || s.metres_per_vo_unit != 0.0408 || s.scale_relative_sigma != 0.0095f ||
        s.scale_source != kuupvo::status_t::SCALE_SOURCE_FUSED || s.scale_height_measurements != 10 ||
        s.scale_wheel_measurements != 8 || s.scale_held_s != 3.25f)
        return "status scale";
    if (!s.slip_known || s.slip_ratio != 0.52f || !s.slipping) return "status slip";
    return "";
}

LcmConfig config_with_bot_core(const std::string& url) {
    LcmConfig config;
    config.url = url;
    config.bot_core_pose = true;
    return config;
}

}  // namespace

TEST_CASE("lcm publisher: pose, status and bot_core pose arrive intact over memq://") {
    const LcmConfig config = config_with_bot_core("memq://");
    auto publisher = LcmPublisher::create(config);
    REQUIRE_MESSAGE(publisher.ok(), publisher.message());
    Receiver receiver;
    receiver.subscribe((*publisher)->connection(), config);

    const kuupvo::pose_t pose = sample_pose();
    const kuupvo::status_t status = sample_status();
    REQUIRE((*publisher)->publish_pose(pose).ok());
    REQUIRE((*publisher)->publish_status(status).ok());
    receiver.wait_for((*publisher)->connection(), 3);
    CHECK(compare_received(receiver, status) == "");
}

TEST_CASE("lcm publisher: without lcm.bot_core_pose no bot_core.pose_t goes out") {
    LcmConfig config;
    config.url = "memq://";
    auto publisher = LcmPublisher::create(config);
    REQUIRE(publisher.ok());
    Receiver receiver;
    receiver.subscribe((*publisher)->connection(), config);
    REQUIRE((*publisher)->publish_pose(sample_pose()).ok());
    receiver.wait_for((*publisher)->connection(), 1);
    (*publisher)->connection().handleTimeout(50);
    CHECK(receiver.poses.size() == 1);
    CHECK(receiver.bot_core_poses.empty());
}

TEST_CASE("lcm publisher: bot_core.pose_t has libbot's fingerprint and layout") {
    // libbot2's bot_core.pose_t (utime, pos[3], vel[3], orientation[4], rotation_rate[3], accel[3]): 8 bytes of
    // fingerprint, then 8 + 16 * 8 bytes of big-endian fields.
    const bot_core::pose_t message = kuupvo::ipc::to_bot_core(sample_pose());
    CHECK(message.getEncodedSize() == 8 + 8 + 16 * 8);
    // The fingerprint depends only on the field names, types and order: base 0x170b77d82958082f, as libbot's
    // generated code has it, sent rotated left by one bit.
    CHECK(bot_core::pose_t::getHash() == 0x2e16efb052b0105eULL);
    std::vector<unsigned char> bytes(static_cast<std::size_t>(message.getEncodedSize()));
    REQUIRE(message.encode(bytes.data(), 0, static_cast<int>(bytes.size())) == static_cast<int>(bytes.size()));
    // The fingerprint leads, big-endian; then utime: 1700000123456 us = 0x0000018BCFE74A40.
    const std::vector<unsigned char> fingerprint(bytes.begin(), bytes.begin() + 8);
    CHECK(fingerprint == std::vector<unsigned char>{0x2e, 0x16, 0xef, 0xb0, 0x52, 0xb0, 0x10, 0x5e});
    const std::vector<unsigned char> utime(bytes.begin() + 8, bytes.begin() + 16);
    CHECK(utime == std::vector<unsigned char>{0x00, 0x00, 0x01, 0x8B, 0xCF, 0xE7, 0x4A, 0x40});
}

TEST_CASE("lcm publisher: URL from the config, else $LCM_DEFAULT_URL, else the host-local default") {
    unsetenv("LCM_DEFAULT_URL");
    CHECK(kuupvo::ipc::resolve_lcm_url("") == "udpm://239.255.76.67:7667?ttl=0");
    setenv("LCM_DEFAULT_URL", "udpm://239.255.76.99:7600?ttl=0", 1);
    CHECK(kuupvo::ipc::resolve_lcm_url("") == "udpm://239.255.76.99:7600?ttl=0");
    CHECK(kuupvo::ipc::resolve_lcm_url("memq://") == "memq://");
    unsetenv("LCM_DEFAULT_URL");

    LcmConfig bad;
    bad.url = "nosuchprovider://x";
    auto publisher = LcmPublisher::create(bad);
    REQUIRE_FALSE(publisher.ok());
    CHECK(publisher.message().find("lcm.url") != std::string::npos);
    CHECK(publisher.message().find("nosuchprovider://x") != std::string::npos);
}

TEST_CASE("lcm publisher: the lcm block is read strictly") {
    auto ok = kuupvo::config::read(
        nlohmann::json::parse(R"({"url": "memq://", "channels": {"pose": "P"}, "bot_core_pose": true})"), LcmConfig{},
        "lcm");
    REQUIRE_MESSAGE(ok.ok(), ok.message());
    CHECK(ok->channels.pose == "P");
    CHECK(ok->channels.status == "VO_STATUS");
    CHECK(ok->bot_core_pose);

    auto empty = kuupvo::config::read(nlohmann::json::parse(R"({"channels": {"status": ""}})"), LcmConfig{}, "lcm");
    REQUIRE_FALSE(empty.ok());
    CHECK(empty.message().find("lcm.channels.status") != std::string::npos);
    auto same =
        kuupvo::config::read(nlohmann::json::parse(R"({"channels": {"status": "VO_POSE"}})"), LcmConfig{}, "lcm");
    REQUIRE_FALSE(same.ok());
    CHECK(same.message().find("must differ") != std::string::npos);
}

TEST_CASE("lcm publisher: end to end over udpm multicast in a private network namespace" *
          doctest::skip(!kuupvo::test::can_make_network_namespace())) {
    // The child gets a network namespace of its own with multicast on loopback, so nothing leaves this test.
    const pid_t child = fork();
    REQUIRE(child >= 0);
    if (child == 0) {
        if (!kuupvo::test::enter_private_multicast_namespace()) _exit(10);
        const LcmConfig config = config_with_bot_core("udpm://239.255.76.67:7667?ttl=0");
        auto publisher = LcmPublisher::create(config);
        if (!publisher.ok()) _exit(12);
        lcm::LCM subscriber(config.url);
        if (!subscriber.good()) _exit(13);
        Receiver receiver;
        receiver.subscribe(subscriber, config);
        const kuupvo::status_t status = sample_status();
        if (!(*publisher)->publish_pose(sample_pose()).ok() || !(*publisher)->publish_status(status).ok()) _exit(14);
        receiver.wait_for(subscriber, 3);
        _exit(compare_received(receiver, status).empty() ? 0 : 15);
    }
    int status = 0;
    REQUIRE(waitpid(child, &status, 0) == child);
    REQUIRE(WIFEXITED(status));
    // 10-14: the namespace or LCM could not be set up; 15: a message was missing or a field differed.
    CHECK(WEXITSTATUS(status) == 0);
}

TEST_CASE("lcm publisher: bot_core.image_t has libbot's fingerprint, so LCM image viewers decode the preview") {
    // The fingerprint bases are libbot's (its generated code has 0x6fee6cb20472ff6a for image_t and
    // 0x4d25b1a682bbfdc7 for image_metadata_t); image_t's hash folds in its nested type's, rotated left by one bit.
    CHECK(bot_core::image_metadata_t::getHash() == 0x9a4b634d0577fb8eULL);
    CHECK(bot_core::image_t::getHash() == 0x14739ffe13d5f5f0ULL);
    bot_core::image_t image{};
    image.utime = 1;
    image.width = 640;
    image.height = 400;
    image.row_stride = 1920;
    image.pixelformat = bot_core::image_t::PIXEL_FORMAT_MJPEG;
    image.size = 3;
    image.data = {0xff, 0xd8, 0xff};
    image.nmetadata = 0;
    // 8 fingerprint, 8 utime, 5 * 4 int32, 3 data, 4 nmetadata.
    CHECK(image.getEncodedSize() == 8 + 8 + 20 + 3 + 4);
    CHECK(bot_core::image_t::PIXEL_FORMAT_MJPEG == 0x47504a4d);  // "MJPG" as a little-endian fourcc
}
