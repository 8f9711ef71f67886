#include <doctest/doctest.h>

#include "daemon/replay_pacer.hpp"

using kuupvo::Timestamp;
using kuupvo::daemon::ReplayPacer;

namespace {
Timestamp ms(std::int64_t v) { return Timestamp::from_ns(v * 1'000'000); }
}  // namespace

TEST_CASE("replay pacer: frames are due at the dataset's intervals from the moment the first was read") {
    ReplayPacer pacer;
    // The dataset's clock starts at 1000 s; the replay at 5 s of monotonic time.
    CHECK(pacer.due(ms(1'000'000), ms(5'000)) == ms(5'000));
    CHECK(pacer.due(ms(1'000'100), ms(5'010)) == ms(5'100));
    CHECK(pacer.due(ms(1'000'250), ms(5'020)) == ms(5'250));  // a gap in the dataset is kept
}

TEST_CASE("replay pacer: a frame read after its time is due in the past, and later frames keep the schedule") {
    ReplayPacer pacer;
    CHECK(pacer.due(ms(0), ms(100)) == ms(100));
    CHECK(pacer.due(ms(100), ms(450)) == ms(200));  // read 250 ms late (a slow disk): it is written at once
    CHECK(pacer.due(ms(200), ms(460)) == ms(300));  // no catching up by skipping, no shifting of the schedule
}

TEST_CASE("replay pacer: a gap of 1e9 s in the stamps is kept (realtime), and counted; 5 s is no long gap") {
    ReplayPacer pacer;
    CHECK(pacer.due(ms(0), ms(100)) == ms(100));
    CHECK(pacer.due(ms(5'000), ms(110)) == ms(5'100));
    CHECK(pacer.long_gaps() == 0);
    CHECK(pacer.due(ms(1'000'000'000'000), ms(5'100)) == ms(1'000'000'000'100));
    CHECK(pacer.due(ms(1'000'000'000'050), ms(5'110)) == ms(1'000'000'000'150));
    CHECK(pacer.due(ms(2'000'000'000'000), ms(5'120)) == ms(2'000'000'000'100));
    CHECK(pacer.long_gaps() == 2);
}
