#include <doctest/doctest.h>

#include <functional>
#include <vector>

#include "common/config/json_visitors.hpp"
#include "daemon/frame_budget.hpp"

using kuupvo::Timestamp;
using kuupvo::daemon::FrameBudget;
using kuupvo::daemon::LoopConfig;

namespace {
constexpr std::int64_t kMs = 1000000;

struct Run {
    std::vector<std::int64_t> taken;
    std::vector<int> levels;  ///< shedding level after each frame
};

/// A camera delivers frame k at k * period; the loop, whenever it is free, takes the newest frame that arrived
/// (waiting for the next one when it has seen them all) and works on it for cost(level) ms of fake time.
Run simulate(FrameBudget& budget, std::int64_t period_ms, std::int64_t frame_count,
             const std::function<std::int64_t(int level)>& cost_ms) {
    Run run;
    std::int64_t now = 0;
    std::int64_t next_unseen = 0;
    while (true) {
        std::int64_t newest = now / (period_ms * kMs);
        if (newest >= frame_count) newest = frame_count - 1;
        if (newest < next_unseen) {
            if (next_unseen >= frame_count) break;
            now = next_unseen * period_ms * kMs;
            newest = next_unseen;
        }
        budget.take(newest);
        next_unseen = newest + 1;
        const std::int64_t start = now;
        now += cost_ms(budget.shedding_level()) * kMs;
        budget.finish(Timestamp::from_ns(start), Timestamp::from_ns(now));
        run.taken.push_back(newest);
        run.levels.push_back(budget.shedding_level());
    }
    return run;
}
}  // namespace

TEST_CASE("frame budget: from the camera rate, or fixed by loop.budget_ms") {
    auto from_rate = FrameBudget::create(LoopConfig{}, 20.0);
    REQUIRE_MESSAGE(from_rate.ok(), from_rate.message());
    CHECK(from_rate->budget_ms() == doctest::Approx(50.0));

    LoopConfig fixed;
    fixed.budget_ms = 80;
    auto budget = FrameBudget::create(fixed, 20.0);
    REQUIRE(budget.ok());
    CHECK(budget->budget_ms() == doctest::Approx(80.0));

    auto no_rate = FrameBudget::create(LoopConfig{}, 0.0);
    REQUIRE_FALSE(no_rate.ok());
    CHECK(no_rate.message().find("loop.budget_ms") != std::string::npos);
}

TEST_CASE("frame budget: a fast pipeline drops no frame and never overruns") {
    auto budget = FrameBudget::create(LoopConfig{}, 20.0);
    REQUIRE(budget.ok());
    const Run run = simulate(*budget, 50, 100, [](int) { return 30; });
    CHECK(run.taken.size() == 100);
    CHECK(budget->counters().captured == 100);
    CHECK(budget->counters().processed == 100);
    CHECK(budget->counters().dropped == 0);
    CHECK(budget->counters().overruns == 0);
}

TEST_CASE("frame budget: a slow pipeline drops exactly the frames it had no time for") {
    auto budget = FrameBudget::create(LoopConfig{}, 20.0);
    REQUIRE(budget.ok());
    // 120 ms per frame at 50 ms per frame: free at 0, 120, 240, 360, 480, 600, 720, 840, 960 ms.
    const Run run = simulate(*budget, 50, 20, [](int) { return 120; });
    const std::vector<std::int64_t> expected{0, 2, 4, 7, 9, 12, 14, 16, 19};
    CHECK(run.taken == expected);
    const auto& c = budget->counters();
    CHECK(c.processed == 9);
    CHECK(c.dropped == 11);
    CHECK(c.captured == 20);
    CHECK(c.captured == c.processed + c.dropped);
    CHECK(c.overruns == 9);
}

TEST_CASE("frame budget: the first frame taken sets the origin; a restarted source sets a new one") {
    auto budget = FrameBudget::create(LoopConfig{}, 20.0);
    REQUIRE(budget.ok());
    CHECK(budget->take(500) == 0);
    budget->finish(Timestamp::from_ns(0), Timestamp::from_ns(10 * kMs));
    CHECK(budget->take(503) == 2);
    budget->finish(Timestamp::from_ns(10 * kMs), Timestamp::from_ns(20 * kMs));
    CHECK(budget->take(0) == 0);
    budget->finish(Timestamp::from_ns(20 * kMs), Timestamp::from_ns(30 * kMs));
    CHECK(budget->counters().captured == 5);
    CHECK(budget->counters().processed == 3);
    CHECK(budget->counters().dropped == 2);
}

TEST_CASE("frame budget: load shedding rises while frames overrun and recovers with slack") {
    LoopConfig config;
    config.load_shedding.enabled = true;
    config.load_shedding.max_level = 3;
    config.load_shedding.overruns_to_raise = 2;
    config.load_shedding.slack_frames_to_lower = 4;
    config.load_shedding.slack_fraction = 0.7;
    auto budget = FrameBudget::create(config, 20.0);
    REQUIRE(budget.ok());

    // A heavy stretch: 90 ms per frame at full quality against a 50 ms budget; each level saves 20 ms.
    const Run heavy = simulate(*budget, 50, 40, [](int level) { return 90 - 20 * level; });
    // Levels 0 -> 1 after two overruns (90, 90), 1 -> 2 after two more (70, 70); at level 2 (50 ms) it fits.
    REQUIRE(heavy.levels.size() >= 6);
    CHECK(heavy.levels[0] == 0);
    CHECK(heavy.levels[1] == 1);
    CHECK(heavy.levels[3] == 2);
    CHECK(heavy.levels.back() == 2);
    CHECK(budget->counters().overruns == 4);

    // Then the scene gets easy (20 ms per frame, well under 0.7 * 50 ms): one level down per 4 frames with slack.
    auto levels_before = budget->shedding_level();
    const Run easy = simulate(*budget, 50, 12, [](int) { return 20; });
    CHECK(levels_before == 2);
    const std::vector<int> expected{2, 2, 2, 1, 1, 1, 1, 0, 0, 0, 0, 0};
    CHECK(easy.levels == expected);
}

TEST_CASE("frame budget: shedding never passes max_level and stays off unless enabled") {
    LoopConfig config;
    config.load_shedding.enabled = true;
    config.load_shedding.max_level = 2;
    config.load_shedding.overruns_to_raise = 1;
    auto budget = FrameBudget::create(config, 20.0);
    REQUIRE(budget.ok());
    simulate(*budget, 50, 30, [](int) { return 200; });
    CHECK(budget->shedding_level() == 2);

    auto off = FrameBudget::create(LoopConfig{}, 20.0);
    REQUIRE(off.ok());
    simulate(*off, 50, 30, [](int) { return 200; });
    CHECK(off->shedding_level() == 0);
    CHECK(off->counters().overruns == off->counters().processed);
}

TEST_CASE("frame budget: the loop block is read strictly") {
    auto ok = kuupvo::config::read(nlohmann::json::parse(R"({"budget_ms": 40, "load_shedding": {"enabled": true}})"),
                                   LoopConfig{}, "loop");
    REQUIRE_MESSAGE(ok.ok(), ok.message());
    CHECK(ok->budget_ms == 40);
    CHECK(ok->load_shedding.enabled);
    auto bad =
        kuupvo::config::read(nlohmann::json::parse(R"({"load_shedding": {"max_level": 0}})"), LoopConfig{}, "loop");
    REQUIRE_FALSE(bad.ok());
    CHECK(bad.message().find("loop.load_shedding.max_level") != std::string::npos);
}

TEST_CASE("frame budget: a reload changes the budget and the shedding bounds, and keeps the counters") {
    LoopConfig config;
    config.load_shedding.enabled = true;
    config.load_shedding.max_level = 3;
    config.load_shedding.overruns_to_raise = 1;
    auto budget = FrameBudget::create(config, 20.0);
    REQUIRE(budget.ok());
    simulate(*budget, 50, 10, [](int) { return 200; });
    REQUIRE(budget->shedding_level() == 3);
    const auto counters = budget->counters();

    LoopConfig lower = config;
    lower.budget_ms = 250;
    lower.load_shedding.max_level = 1;
    REQUIRE(budget->reconfigure(lower).ok());
    CHECK(budget->budget_ms() == doctest::Approx(250.0));
    CHECK(budget->shedding_level() == 1);  // clamped to the new max_level
    CHECK(budget->counters().processed == counters.processed);
    CHECK(budget->counters().overruns == counters.overruns);

    LoopConfig off;  // shedding off, budget from the camera rate again
    REQUIRE(budget->reconfigure(off).ok());
    CHECK(budget->shedding_level() == 0);
    CHECK(budget->budget_ms() == doctest::Approx(50.0));
}

TEST_CASE("frame budget: a reload that needs a frame rate the source lacks is refused and changes nothing") {
    LoopConfig fixed;
    fixed.budget_ms = 80;
    auto budget = FrameBudget::create(fixed, 0.0);  // a source without a frame rate
    REQUIRE(budget.ok());
    auto refused = budget->reconfigure(LoopConfig{});
    REQUIRE_FALSE(refused.ok());
    CHECK(refused.message().find("loop.budget_ms") != std::string::npos);
    CHECK(budget->budget_ms() == doctest::Approx(80.0));
}

TEST_CASE("frame budget: start_at counts the frames before the first take as dropped") {
    auto budget = FrameBudget::create(LoopConfig{}, 20.0);
    REQUIRE(budget.ok());
    budget->start_at(0);
    CHECK(budget->take(3) == 3);
    budget->finish(Timestamp::from_ns(0), Timestamp::from_ns(10 * kMs));
    CHECK(budget->counters().captured == 4);
    CHECK(budget->counters().dropped == 3);
    CHECK(budget->counters().processed == 1);
}
