#pragma once
// cv::resize(src, dst, size, 0, 0, cv::INTER_LINEAR_EXACT) for 8-bit grey images, to the bit: the ORB front-end's
// pyramid, each level from the one before, a large share of the front-end's work in cv::resize. The result is a sum
// of exact integer products, the source pixels times 8-bit fixed-point weights per
// axis, rounded once; so the two passes may run in either order. Here the vertical one runs first, along whole rows
// in vector lanes, and the horizontal one gathers its pairs from that row, four outputs to a dot product. The
// weights are computed as OpenCV's are, in its software double precision (cv::softdouble), so that they are the
// same on every CPU.
//
// Every pair of sizes is checked once against cv::resize on a random image; where the two differ (an OpenCV whose
// INTER_LINEAR_EXACT is not this, or a hardware abstraction layer that takes the call), that pair goes on through
// cv::resize, and a warning says so.
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace kuupvo::vo {

class ExactLinearResize {
public:
    /// dst = src resized to `size` (CV_8UC1 only, both sides at least 2 px; anything else goes to cv::resize).
    void resize(const cv::Mat& src, cv::Mat& dst, cv::Size size);

    /// Whether resizing `from` to `to` runs here rather than in cv::resize (it builds that pair's tables).
    bool runs_here(cv::Size from, cv::Size to);

private:
    /// Per output index along one axis: the first of its two source indices, and their two weights (sum 256)
    /// side by side, as dot products take them.
    struct Axis {
        std::vector<int> first;
        std::vector<std::int16_t> weight_pairs;
    };
    struct Plan {
        cv::Size from, to;
        Axis x, y;
        bool same_as_opencv = false;
    };

    /// Both sides at least 2 px in the source and 1 px in the output: each output pixel has two source pixels
    /// per axis to blend.
    static bool sizes_supported(cv::Size from, cv::Size to) {
        return from.width >= 2 && from.height >= 2 && to.width >= 1 && to.height >= 1;
    }
    static Axis axis(int from, int to);
    const Plan& plan(cv::Size from, cv::Size to);
    void run(const Plan& plan, const cv::Mat& src, cv::Mat& dst);

    std::vector<Plan> plans_;
    /// One output row's vertical blend along the source's width, less 2^15 so that it fits signed 16-bit lanes.
    std::vector<std::int16_t> blended_row_;
};

}  // namespace kuupvo::vo
