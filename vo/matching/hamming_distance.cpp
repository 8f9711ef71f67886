#include "vo/matching/hamming_distance.hpp"

#include <cstring>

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

/// nearest_rows with the word count and the train side chosen at run time.
template <int kWords>
void nearest_rows_of(const std::uint64_t* query, int query_rows, const std::uint64_t* train, int train_rows,
                     int words, TwoNearest* of_query, TwoNearest* of_train) {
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

void hamming_nearest(const cv::Mat& query, const cv::Mat& train, std::vector<TwoNearest>& nearest_train_of_query,
                     std::vector<TwoNearest>* nearest_query_of_train) {
    CV_Assert(query.type() == CV_8U && train.type() == CV_8U && (query.empty() || train.empty() ||
                                                                 query.cols == train.cols));
    nearest_train_of_query.assign(static_cast<std::size_t>(query.rows), TwoNearest{});
    if (nearest_query_of_train != nullptr) nearest_query_of_train->assign(static_cast<std::size_t>(train.rows),
                                                                          TwoNearest{});
    if (query.empty() || train.empty()) return;
    const int words = (query.cols + 7) / 8;
    std::vector<std::uint64_t> packed_query, packed_train;
    pack_words(query, words, packed_query);
    pack_words(train, words, packed_train);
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
