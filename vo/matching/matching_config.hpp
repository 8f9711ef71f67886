#pragma once
// Config of descriptor matching: the "vo.matching" block.
#include <array>

#include "common/config/schema.hpp"

namespace kuupvo::vo {

enum class MatcherType { brute_force, flann };

inline constexpr std::array<config::Name<MatcherType>, 2> kMatcherNames{{
    {"brute_force", MatcherType::brute_force},
    {"flann", MatcherType::flann},
}};

enum class MatchFilter {
    ratio_test,   ///< Lowe's: keep the nearest neighbour when it is clearly nearer than the second nearest
    cross_check,  ///< keep a pair only when each is the other's nearest neighbour
};

inline constexpr std::array<config::Name<MatchFilter>, 2> kMatchFilterNames{{
    {"ratio_test", MatchFilter::ratio_test},
    {"cross_check", MatchFilter::cross_check},
}};

/// FLANN's indexes: LSH for binary descriptors, randomised KD-trees for float ones. Each key's meaning and range
/// are in describe() below, as for every struct of this file.
struct FlannConfig {
    int lsh_tables = 12;
    int lsh_key_bits = 20;
    int lsh_multi_probe = 2;
    int kd_trees = 4;
    int checks = 32;
};

template <class V>
void describe(V& v, FlannConfig& c) {
    v.field("lsh_tables", c.lsh_tables, config::Range<int>{1, 64}, config::Doc("LSH hash tables"));
    v.field("lsh_key_bits", c.lsh_key_bits, config::Range<int>{4, 32}, config::Doc("bits per LSH key"));
    v.field("lsh_multi_probe", c.lsh_multi_probe, config::Range<int>{0, 8},
            config::Doc("neighbouring LSH buckets probed"));
    v.field("kd_trees", c.kd_trees, config::Range<int>{1, 64}, config::Doc("randomised KD-trees"));
    v.field("checks", c.checks, config::Range<int>{1, 10000},
            config::Doc("leaves visited per query (more: slower, more exact)"));
}

/// Guided matching: a tracked map point is matched only to features near where its projection predicts it.
struct GuidedConfig {
    double window_px = 15;
};

template <class V>
void describe(V& v, GuidedConfig& c) {
    v.field(
        "window_px", c.window_px, config::Range<double>{1.0, 1000.0},
        config::Doc("guided matching: radius of the search window around a map point's predicted position").unit("px"));
}

/// The "vo.matching" block.
struct MatchingConfig {
    MatcherType matcher = MatcherType::brute_force;
    MatchFilter filter = MatchFilter::ratio_test;
    double ratio = 0.8;
    double max_distance = 0;
    FlannConfig flann;
    GuidedConfig guided;
};

template <class V>
void describe(V& v, MatchingConfig& c) {
    v.choice("matcher", c.matcher, kMatcherNames,
             config::Doc("brute force (Hamming for binary descriptors, L2 for float ones) or FLANN (LSH for binary, "
                         "KD-trees for float)"));
    v.choice("filter", c.filter, kMatchFilterNames,
             config::Doc("Lowe's ratio test on the two nearest neighbours, or mutual nearest neighbours"));
    v.field("ratio", c.ratio, config::Range<double>{0.1, 1.0},
            config::Doc("ratio test: nearest / second-nearest distance must be below this"));
    v.field("max_distance", c.max_distance, config::Range<double>{0.0, 1e6},
            config::Doc("largest descriptor distance accepted (Hamming bits or L2); 0: no limit"));
    v.section("flann", c.flann);
    v.section("guided", c.guided);
}

}  // namespace kuupvo::vo
