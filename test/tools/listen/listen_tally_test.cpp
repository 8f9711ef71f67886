#include <doctest/doctest.h>

#include "tools/listen/listen_tally.hpp"

using kuupvo::listen::ListenTally;

namespace {
kuupvo::pose_t pose(std::int64_t sequence) {
    kuupvo::pose_t p{};
    p.frame_sequence = sequence;
    p.orientation[0] = 1;
    return p;
}
kuupvo::status_t status(std::int8_t state, std::int64_t captured, std::int64_t processed, std::int64_t dropped) {
    kuupvo::status_t s{};
    s.state = state;
    s.frames_captured = captured;
    s.frames_processed = processed;
    s.frames_dropped = dropped;
    s.message = "tracking";
    return s;
}
}  // namespace

TEST_CASE("kuupvo-listen tally: counts that add up, one pose per processed frame") {
    ListenTally tally;
    tally.add(status(kuupvo::status_t::STATE_STARTING, 0, 0, 0));
    for (std::int64_t n : {0, 2, 3}) tally.add(pose(n));
    CHECK_FALSE(tally.stopping_seen());
    tally.add(status(kuupvo::status_t::STATE_STOPPING, 4, 3, 1));
    CHECK(tally.stopping_seen());
    CHECK(tally.disagreements().empty());
    CHECK(tally.report().find("3 poses (frames 0 to 3), 2 status messages") != std::string::npos);
    CHECK(tally.report().find("one pose per processed frame") != std::string::npos);
}

TEST_CASE("kuupvo-listen tally: what does not add up is named") {
    ListenTally tally;
    tally.add(pose(5));
    tally.add(pose(4));                                             // not rising
    tally.add(status(kuupvo::status_t::STATE_TRACKING, 10, 6, 3));  // 10 != 6 + 3
    tally.add(status(kuupvo::status_t::STATE_STOPPING, 10, 7, 3));  // 7 processed, but 2 poses
    const auto problems = tally.disagreements();
    REQUIRE(problems.size() == 3);
    CHECK(problems[0].find("captured != processed + dropped") != std::string::npos);
    CHECK(problems[1].find("did not rise") != std::string::npos);
    CHECK(problems[2].find("2 poses received, but the last status says 7") != std::string::npos);
}
