#include <doctest/doctest.h>

#include <cstdlib>
#include <string>
#include <vector>

#include "daemon/systemd_notify.hpp"
#include "test/support/data.hpp"
#include "test/support/fake_notify_socket.hpp"

using kuupvo::Timestamp;
using kuupvo::daemon::SystemdNotifier;
using kuupvo::daemon::WatchdogPolicy;
using kuupvo::test::FakeNotifySocket;

namespace {
constexpr std::int64_t kSecond = 1000000000;

Timestamp at_seconds(double s) { return Timestamp::from_seconds(s); }
}  // namespace

TEST_CASE("watchdog policy: pings every half period, only after progress") {
    WatchdogPolicy policy(2 * kSecond);
    CHECK(policy.ping_due(at_seconds(0.0), 0));
    CHECK_FALSE(policy.ping_due(at_seconds(0.5), 5));  // too soon
    CHECK(policy.ping_due(at_seconds(1.0), 6));
    CHECK_FALSE(policy.ping_due(at_seconds(2.0), 6));  // stuck: no progress since the last ping
    CHECK_FALSE(policy.ping_due(at_seconds(5.0), 6));
    CHECK(policy.ping_due(at_seconds(5.1), 7));  // progress again
}

TEST_CASE("systemd notify: READY, STATUS, periodic WATCHDOG, none while stuck, STOPPING on a fake NOTIFY_SOCKET") {
    kuupvo::test::TempDir dir;
    FakeNotifySocket fake(dir.file("notify"), "2000000");
    REQUIRE(fake.bound());

    SystemdNotifier notifier = SystemdNotifier::from_environment();
    REQUIRE(notifier.connected());
    REQUIRE(notifier.watchdog_period_ns().has_value());
    CHECK(*notifier.watchdog_period_ns() == 2 * kSecond);

    notifier.ready();
    notifier.status("tracking, 19.8 fps\nsecond line");
    CHECK(fake.received() == std::vector<std::string>{"READY=1", "STATUS=tracking, 19.8 fps second line"});

    // The loop polls every 0.1 s of fake time: 10 frames per second of progress for 5 s gives a ping per second.
    std::uint64_t frames = 0;
    int pings = 0;
    for (int tick = 0; tick <= 50; ++tick) {
        frames += 2;
        if (notifier.watchdog(at_seconds(tick * 0.1), frames)) ++pings;
    }
    CHECK(pings == 6);  // at 0, 1, 2, 3, 4, 5 s
    const auto pinged = fake.received();
    CHECK(pinged.size() == 6);
    for (const auto& message : pinged) CHECK(message == "WATCHDOG=1");

    // Stuck for 5 s: the loop still polls, but no frame is processed, so no ping goes out.
    for (int tick = 51; tick <= 100; ++tick) CHECK_FALSE(notifier.watchdog(at_seconds(tick * 0.1), frames));
    CHECK(fake.received().empty());

    // Progress resumes: the next poll pings.
    CHECK(notifier.watchdog(at_seconds(10.1), frames + 1));
    notifier.stopping();
    CHECK(fake.received() == std::vector<std::string>{"WATCHDOG=1", "STOPPING=1"});
}

TEST_CASE("systemd notify: without NOTIFY_SOCKET or WATCHDOG_USEC nothing is sent and the watchdog is off") {
    unsetenv("NOTIFY_SOCKET");
    unsetenv("WATCHDOG_USEC");
    SystemdNotifier notifier = SystemdNotifier::from_environment();
    CHECK_FALSE(notifier.connected());
    CHECK_FALSE(notifier.watchdog_period_ns().has_value());
    CHECK_FALSE(notifier.watchdog(at_seconds(100.0), 1));
    notifier.ready();  // a no-op that must not fail
}
