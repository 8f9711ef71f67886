#pragma once
// Slip episodes in the tests of the metric scale: the ones the scale estimator reports, gathered from its per-frame
// `slipping` flag, and the check that they match the sequence's true ones.
#include <vector>

namespace kuupvo::test {

struct SlipEpisode {
    double start_s = 0, end_s = 0;
};

/// Gathers episodes from the first to the last frame of each run of frames flagged slipping; an episode still open
/// at the last frame is not counted.
class SlipEpisodeRecorder {
public:
    void add(double time_s, bool slipping);
    const std::vector<SlipEpisode>& episodes() const { return episodes_; }

private:
    std::vector<SlipEpisode> episodes_;
    bool in_episode_ = false;
    SlipEpisode open_;
};

/// As many episodes detected as there were, and each true one found with its start and end within 1 s.
void check_slips_found_within_1s(const std::vector<SlipEpisode>& truth, const std::vector<SlipEpisode>& detected);

}  // namespace kuupvo::test
