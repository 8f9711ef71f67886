#include "vo/matching/hamming_distance.hpp"

#include <algorithm>
#include <cstring>

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define KUUPVO_X86_HAMMING_KERNELS 1
#endif
#if defined(__aarch64__) && defined(__ARM_NEON)
#include <arm_neon.h>
#define KUUPVO_NEON_HAMMING_KERNEL 1
#endif

namespace kuupvo::vo {

namespace {

// x86-64's baseline has no POPCNT instruction, so without it __builtin_popcountll is a dozen bit operations. The
// loops are built twice, with and without it, and the loader picks the one the CPU can run. ARM's NEON has a
// population count in its baseline.
#if defined(__x86_64__) && defined(__GNUC__)
#define KUUPVO_WITH_POPCNT __attribute__((target_clones("popcnt", "default")))
#else
#define KUUPVO_WITH_POPCNT
#endif

/// Descriptors as 64-bit words, a row's tail padded with zero bytes (which add nothing to a distance).
void pack_words(const cv::Mat& descriptors, int words, std::vector<std::uint64_t>& packed) {
    packed.assign(static_cast<std::size_t>(descriptors.rows) * static_cast<std::size_t>(words), 0);
    for (int r = 0; r < descriptors.rows; ++r)
        std::memcpy(packed.data() + static_cast<std::size_t>(r) * static_cast<std::size_t>(words),
                    descriptors.ptr<std::uint8_t>(r), static_cast<std::size_t>(descriptors.cols));
}

/// Keeps `distance` to row `index` if it is among the two nearest so far; an equal distance does not displace
/// the earlier row.
inline void offer(TwoNearest& n, int index, int distance) {
    if (distance < n.distance) {
        n.second_distance = n.distance;
        n.distance = distance;
        n.index = index;
    } else if (distance < n.second_distance) {
        n.second_distance = distance;
    }
}

/// Offers the rows of a vector's lanes whose bit is set in `closer` (distances in `distances`), lowest row first.
template <class Distance>
inline void offer_lanes(TwoNearest& best, int first_row, unsigned closer, const Distance* distances) {
    while (closer != 0) {
        const int lane = __builtin_ctz(closer);
        closer &= closer - 1;
        offer(best, first_row + lane, static_cast<int>(distances[lane]));
    }
}

/// kWords > 0: that many words per row, known when compiled (ORB's 32 bytes are 4); 0: `words` at run time.
/// kOfTrain: also keep each train row's nearest query row. Both are template arguments so that the inner loop is
/// unrolled and has no test it does not need.
template <int kWords, bool kOfTrain>
KUUPVO_WITH_POPCNT void nearest_rows(const std::uint64_t* query, int query_rows, const std::uint64_t* train,
                                     int train_rows, int words, TwoNearest* of_query, TwoNearest* of_train) {
    const int n = kWords > 0 ? kWords : words;
    for (int q = 0; q < query_rows; ++q) {
        const std::uint64_t* a = query + static_cast<std::size_t>(q) * static_cast<std::size_t>(n);
        TwoNearest best;
        for (int t = 0; t < train_rows; ++t) {
            const std::uint64_t* b = train + static_cast<std::size_t>(t) * static_cast<std::size_t>(n);
            int distance = 0;
#pragma GCC unroll 8
            for (int w = 0; w < n; ++w) distance += __builtin_popcountll(a[w] ^ b[w]);
            offer(best, t, distance);
            if constexpr (kOfTrain) {
                if (distance < of_train[t].distance) {
                    of_train[t].distance = distance;
                    of_train[t].index = q;
                }
            }
        }
        of_query[q] = best;
    }
}

#ifdef KUUPVO_X86_HAMMING_KERNELS
// ORB's 32-byte descriptors against a whole frame's, several train rows per vector: the train rows in blocks of
// eight, each block word by word (word w of its eight rows side by side), so that one query word meets eight rows'
// words in one XOR, counted by AVX-512's VPOPCNTQ. (An AVX2 nibble-table kernel was measured too little faster than
// the scalar loop to keep: docs/decisions.md.) Only rows that come
// nearer than the second nearest so far go through offer(), in index order, so the results are the scalar loop's,
// ties included.
constexpr int kBlockRows = 8, kBlockWords = 4;

/// Train rows as blocks (see above), the last block's missing rows zero.
void pack_blocks(const cv::Mat& descriptors, std::vector<std::uint64_t>& blocks) {
    const int block_count = (descriptors.rows + kBlockRows - 1) / kBlockRows;
    blocks.assign(static_cast<std::size_t>(block_count) * kBlockRows * kBlockWords, 0);
    for (int r = 0; r < descriptors.rows; ++r) {
        std::uint64_t words[kBlockWords];
        std::memcpy(words, descriptors.ptr<std::uint8_t>(r), sizeof(words));
        std::uint64_t* block = blocks.data() + static_cast<std::size_t>(r / kBlockRows) * kBlockRows * kBlockWords;
        for (int w = 0; w < kBlockWords; ++w) block[w * kBlockRows + r % kBlockRows] = words[w];
    }
}

/// The mask of a block's rows that exist.
inline unsigned rows_in_block(int block, int train_rows) {
    const int rows = std::min(kBlockRows, train_rows - block * kBlockRows);
    return (1u << rows) - 1;
}

__attribute__((target("avx512f,avx512vpopcntdq"))) void nearest_blocks_avx512(const std::uint64_t* query,
                                                                              int query_rows,
                                                                              const std::uint64_t* blocks,
                                                                              int train_rows, TwoNearest* of_query) {
    const int block_count = (train_rows + kBlockRows - 1) / kBlockRows;
    alignas(64) std::uint64_t distances[kBlockRows];
    for (int q = 0; q < query_rows; ++q) {
        const std::uint64_t* a = query + static_cast<std::size_t>(q) * kBlockWords;
        const __m512i q0 = _mm512_set1_epi64(static_cast<long long>(a[0]));
        const __m512i q1 = _mm512_set1_epi64(static_cast<long long>(a[1]));
        const __m512i q2 = _mm512_set1_epi64(static_cast<long long>(a[2]));
        const __m512i q3 = _mm512_set1_epi64(static_cast<long long>(a[3]));
        TwoNearest best;
        for (int b = 0; b < block_count; ++b) {
            const std::uint64_t* block = blocks + static_cast<std::size_t>(b) * kBlockRows * kBlockWords;
            __m512i d = _mm512_popcnt_epi64(_mm512_xor_si512(q0, _mm512_loadu_si512(block)));
            d = _mm512_add_epi64(d, _mm512_popcnt_epi64(_mm512_xor_si512(q1, _mm512_loadu_si512(block + 8))));
            d = _mm512_add_epi64(d, _mm512_popcnt_epi64(_mm512_xor_si512(q2, _mm512_loadu_si512(block + 16))));
            d = _mm512_add_epi64(d, _mm512_popcnt_epi64(_mm512_xor_si512(q3, _mm512_loadu_si512(block + 24))));
            unsigned closer = _mm512_cmplt_epi64_mask(d, _mm512_set1_epi64(best.second_distance));
            if (b == block_count - 1) closer &= rows_in_block(b, train_rows);
            if (closer == 0) continue;
            _mm512_store_si512(distances, d);
            offer_lanes(best, b * kBlockRows, closer, distances);
        }
        of_query[q] = best;
    }
}
#endif

#ifdef KUUPVO_NEON_HAMMING_KERNEL
// ORB's 32-byte descriptors on the Jetson's ARM cores, four train rows at a time: each row's XOR with the query
// counted per byte (CNT), the four rows' 16-byte counts folded by pairwise adds into one 32-bit lane per row, so that
// one compare finds the rows nearer than the second nearest so far. The train rows are the portable loop's packed
// rows, the last group padded with zero rows that its mask drops; the rows that pass go through offer() in index
// order, so the results are the portable loop's, ties included.
constexpr int kNeonRows = 4, kNeonWords = 4;

void nearest_rows_neon(const std::uint64_t* query, int query_rows, const std::uint64_t* train, int train_rows,
                       TwoNearest* of_query) {
    const int groups = (train_rows + kNeonRows - 1) / kNeonRows;
    const unsigned last_group_rows = (1u << (train_rows - (groups - 1) * kNeonRows)) - 1;
    const uint32x4_t lane_bits = {1, 2, 4, 8};
    alignas(16) std::uint32_t distances[kNeonRows];
    for (int q = 0; q < query_rows; ++q) {
        const auto* a = reinterpret_cast<const std::uint8_t*>(query + static_cast<std::size_t>(q) * kNeonWords);
        const uint8x16_t a0 = vld1q_u8(a), a1 = vld1q_u8(a + 16);
        TwoNearest best;
        for (int g = 0; g < groups; ++g) {
            const auto* t =
                reinterpret_cast<const std::uint8_t*>(train + static_cast<std::size_t>(g) * kNeonRows * kNeonWords);
            // Per byte at most 16 bits; folded, at most 256 a row.
            uint8x16_t counts[kNeonRows];
            for (int r = 0; r < kNeonRows; ++r)
                counts[r] = vaddq_u8(vcntq_u8(veorq_u8(a0, vld1q_u8(t + 32 * r))),
                                     vcntq_u8(veorq_u8(a1, vld1q_u8(t + 32 * r + 16))));
            const uint8x16_t folded = vpaddq_u8(vpaddq_u8(counts[0], counts[1]), vpaddq_u8(counts[2], counts[3]));
            const uint32x4_t d = vpaddlq_u16(vpaddlq_u8(folded));
            const uint32x4_t nearer = vcltq_u32(d, vdupq_n_u32(static_cast<std::uint32_t>(best.second_distance)));
            unsigned closer = vaddvq_u32(vandq_u32(nearer, lane_bits));
            if (g == groups - 1) closer &= last_group_rows;
            if (closer == 0) continue;
            vst1q_u32(distances, d);
            offer_lanes(best, g * kNeonRows, closer, distances);
        }
        of_query[q] = best;
    }
}
#endif

/// nearest_rows with the word count and the train side chosen at run time.
template <int kWords>
void nearest_rows_of(const std::uint64_t* query, int query_rows, const std::uint64_t* train, int train_rows, int words,
                     TwoNearest* of_query, TwoNearest* of_train) {
    if (of_train != nullptr) {
        nearest_rows<kWords, true>(query, query_rows, train, train_rows, words, of_query, of_train);
    } else {
        nearest_rows<kWords, false>(query, query_rows, train, train_rows, words, of_query, nullptr);
    }
}

}  // namespace

KUUPVO_WITH_POPCNT int hamming_distance(const std::uint8_t* a, const std::uint8_t* b, int bytes) {
    int distance = 0;
    int i = 0;
    for (; i + 8 <= bytes; i += 8) {
        std::uint64_t x, y;
        std::memcpy(&x, a + i, 8);
        std::memcpy(&y, b + i, 8);
        distance += __builtin_popcountll(x ^ y);
    }
    for (; i < bytes; ++i) distance += __builtin_popcount(static_cast<unsigned>(a[i] ^ b[i]));
    return distance;
}

std::vector<HammingKernel> hamming_kernels_available() {
    std::vector<HammingKernel> kernels;
#ifdef KUUPVO_X86_HAMMING_KERNELS
    if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vpopcntdq"))
        kernels.push_back(HammingKernel::avx512);
#endif
#ifdef KUUPVO_NEON_HAMMING_KERNEL
    kernels.push_back(HammingKernel::neon);  // NEON is part of every aarch64 CPU
#endif
    kernels.push_back(HammingKernel::portable);
    return kernels;
}

void hamming_nearest(const cv::Mat& query, const cv::Mat& train, std::vector<TwoNearest>& nearest_train_of_query,
                     std::vector<TwoNearest>* nearest_query_of_train) {
    static const HammingKernel fastest = hamming_kernels_available().front();
    hamming_nearest(query, train, nearest_train_of_query, nearest_query_of_train, fastest);
}

void hamming_nearest(const cv::Mat& query, const cv::Mat& train, std::vector<TwoNearest>& nearest_train_of_query,
                     std::vector<TwoNearest>* nearest_query_of_train, HammingKernel kernel) {
    CV_Assert(query.type() == CV_8U && train.type() == CV_8U &&
              (query.empty() || train.empty() || query.cols == train.cols));
    static const std::vector<HammingKernel> available = hamming_kernels_available();
    // A vector kernel's instructions on a CPU without them would stop the process.
    CV_Assert(std::find(available.begin(), available.end(), kernel) != available.end());
    nearest_train_of_query.assign(static_cast<std::size_t>(query.rows), TwoNearest{});
    if (nearest_query_of_train != nullptr)
        nearest_query_of_train->assign(static_cast<std::size_t>(train.rows), TwoNearest{});
    if (query.empty() || train.empty()) return;
    const int words = (query.cols + 7) / 8;
    std::vector<std::uint64_t> packed_query, packed_train;
    pack_words(query, words, packed_query);
#ifdef KUUPVO_X86_HAMMING_KERNELS
    if (kernel == HammingKernel::avx512 && query.cols == kBlockWords * 8 && nearest_query_of_train == nullptr) {
        pack_blocks(train, packed_train);
        nearest_blocks_avx512(packed_query.data(), query.rows, packed_train.data(), train.rows,
                              nearest_train_of_query.data());
        return;
    }
#endif
    pack_words(train, words, packed_train);
#ifdef KUUPVO_NEON_HAMMING_KERNEL
    if (kernel == HammingKernel::neon && query.cols == kNeonWords * 8 && nearest_query_of_train == nullptr) {
        const int groups = (train.rows + kNeonRows - 1) / kNeonRows;
        packed_train.resize(static_cast<std::size_t>(groups) * kNeonRows * kNeonWords, 0);
        nearest_rows_neon(packed_query.data(), query.rows, packed_train.data(), train.rows,
                          nearest_train_of_query.data());
        return;
    }
#endif
    TwoNearest* of_train = nearest_query_of_train != nullptr ? nearest_query_of_train->data() : nullptr;
    if (words == 4) {
        nearest_rows_of<4>(packed_query.data(), query.rows, packed_train.data(), train.rows, words,
                           nearest_train_of_query.data(), of_train);
    } else {
        nearest_rows_of<0>(packed_query.data(), query.rows, packed_train.data(), train.rows, words,
                           nearest_train_of_query.data(), of_train);
    }
}

}  // namespace kuupvo::vo
