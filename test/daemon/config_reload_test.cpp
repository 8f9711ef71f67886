#include <doctest/doctest.h>

#include "daemon/config_reload.hpp"

using kuupvo::daemon::compare_configs;
using kuupvo::daemon::KuupvodConfig;

TEST_CASE("config reload: the log level, the loop block and the status rate change live; the rest needs a restart") {
    const KuupvodConfig running;
    KuupvodConfig reloaded;
    CHECK(compare_configs(running, reloaded).empty());

    reloaded.log.level = kuupvo::log::Level::debug;
    reloaded.loop.budget_ms = 40;
    reloaded.loop.load_shedding.enabled = true;
    reloaded.lcm.status_hz = 2;
    reloaded.lcm.url = "memq://";
    reloaded.frame_ring.slots = 4;
    reloaded.vo.features.max_features = 500;
    const auto changes = compare_configs(running, reloaded);
    CHECK(changes.live ==
          std::vector<std::string>{"log.level", "loop.budget_ms", "loop.load_shedding.enabled", "lcm.status_hz"});
    CHECK(changes.need_restart == std::vector<std::string>{"frame_ring.slots", "vo.features.max_features", "lcm.url"});

    const KuupvodConfig applied = kuupvo::daemon::with_live_part(running, reloaded);
    CHECK(applied.log.level == kuupvo::log::Level::debug);
    CHECK(applied.loop.budget_ms == 40);
    CHECK(applied.lcm.status_hz == 2);
    CHECK(applied.lcm.url.empty());
    CHECK(applied.frame_ring.slots == 8);
    // What was not applied still shows as a change at the next reload.
    CHECK(compare_configs(applied, reloaded).need_restart.size() == 3);
    CHECK(compare_configs(applied, reloaded).live.empty());
}
