#pragma once
// Hamming distances between binary descriptors (ORB, BRISK, AKAZE's MLDB), with the CPU's population count.
// OpenCV's cv::hal::normHamming is a function call per pair; the portable loop here counts packed 64-bit words with
// the CPU's population count, on x86-64 an AVX-512 kernel takes eight train rows at once and on aarch64 a NEON one
// four. Brute-force matching
// computes every pair of two frames' features (1500 x 1500 with ORB on KITTI), so the cost per pair is the
// matcher's cost (figures: docs/decisions.md, "Hamming kernels").
#include <climits>
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace kuupvo::vo {

/// The Hamming distance of two descriptors of `bytes` bytes each.
int hamming_distance(const std::uint8_t* a, const std::uint8_t* b, int bytes);

/// A descriptor's nearest and second-nearest rows of another set.
struct TwoNearest {
    int index = -1;                 ///< the nearest row, -1 when the other set is empty
    int distance = INT_MAX;         ///< its distance
    int second_distance = INT_MAX;  ///< the second-nearest row's distance, INT_MAX when there is none
};

/// For every row of `query`, its two nearest rows of `train`; with `nearest_query_of_train`, also every train row's
/// nearest query row (its second_distance is not filled). Both are CV_8U matrices with one descriptor per row, of
/// one length. Ties go to the lower index, as in OpenCV's brute-force matcher, so the matches are the same.
void hamming_nearest(const cv::Mat& query, const cv::Mat& train, std::vector<TwoNearest>& nearest_train_of_query,
                     std::vector<TwoNearest>* nearest_query_of_train);

/// How hamming_nearest runs: 32-byte descriptors without the train side (ORB with the ratio test) go through
/// AVX-512 (with VPOPCNTQ) on x86-64 where the CPU has it, and through NEON on aarch64 (every such CPU has it);
/// everything else is portable C++ with the CPU's population count. All give the same results.
enum class HammingKernel { portable, avx512, neon };

/// The kernels this CPU can run, fastest first; hamming_nearest above takes the first.
std::vector<HammingKernel> hamming_kernels_available();

/// hamming_nearest with a given kernel (one of hamming_kernels_available()), for tests and benchmarks.
void hamming_nearest(const cv::Mat& query, const cv::Mat& train, std::vector<TwoNearest>& nearest_train_of_query,
                     std::vector<TwoNearest>* nearest_query_of_train, HammingKernel kernel);

}  // namespace kuupvo::vo
