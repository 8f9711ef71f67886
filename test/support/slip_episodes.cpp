#include "test/support/slip_episodes.hpp"

#include <cmath>

#include <doctest/doctest.h>

namespace kuupvo::test {

void SlipEpisodeRecorder::add(double time_s, bool slipping) {
    if (slipping) {
        if (!in_episode_) open_.start_s = time_s;
        in_episode_ = true;
        open_.end_s = time_s;
    } else if (in_episode_) {
        episodes_.push_back(open_);
        in_episode_ = false;
    }
}

void check_slips_found_within_1s(const std::vector<SlipEpisode>& truth, const std::vector<SlipEpisode>& detected) {
    CHECK(detected.size() == truth.size());
    for (const SlipEpisode& t : truth) {
        bool found = false;
        for (const SlipEpisode& seen : detected)
            found = found || (std::abs(seen.start_s - t.start_s) <= 1.0 && std::abs(seen.end_s - t.end_s) <= 1.0);
        CHECK_MESSAGE(found, "slip episode " << t.start_s << " .. " << t.end_s << " s not detected within 1 s");
    }
}

}  // namespace kuupvo::test
