#include "vo/matching/descriptor_matcher.hpp"

#include <algorithm>
#include <array>

#include <opencv2/flann.hpp>

#include "common/log.hpp"
#include "vo/matching/hamming_distance.hpp"

namespace kuupvo::vo {

namespace {

cv::Ptr<cv::DescriptorMatcher> make_brute_force(const MatchingConfig&, bool binary) {
    return cv::BFMatcher::create(binary ? cv::NORM_HAMMING : cv::NORM_L2, /*crossCheck=*/false);
}

cv::Ptr<cv::DescriptorMatcher> make_flann(const MatchingConfig& config, bool binary) {
    const FlannConfig& c = config.flann;
    cv::Ptr<cv::flann::IndexParams> index;
    if (binary)
        index = cv::makePtr<cv::flann::LshIndexParams>(c.lsh_tables, c.lsh_key_bits, c.lsh_multi_probe);
    else
        index = cv::makePtr<cv::flann::KDTreeIndexParams>(c.kd_trees);
    return cv::makePtr<cv::FlannBasedMatcher>(index, cv::makePtr<cv::flann::SearchParams>(c.checks));
}

struct MatcherFactory {
    MatcherType type;
    cv::Ptr<cv::DescriptorMatcher> (*make)(const MatchingConfig&, bool binary);
};

// The one table from config names (kMatcherNames) to matchers.
constexpr std::array<MatcherFactory, 2> kMatcherFactories{{
    {MatcherType::brute_force, &make_brute_force},
    {MatcherType::flann, &make_flann},
}};

}  // namespace

Result<DescriptorMatcher> DescriptorMatcher::create(const MatchingConfig& config) {
    for (const auto& entry : kMatcherFactories)
        if (entry.type == config.matcher) return DescriptorMatcher(config);
    return make_error("vo.matching.matcher: no matcher is registered for '" +
                      std::string(config::name_of(config.matcher, kMatcherNames)) + "'");
}

Status check_matchable(const Features& query, const Features& train) {
    for (const Features* f : {&query, &train}) {
        if (f->descriptors.rows != static_cast<int>(f->keypoints.size()))
            return make_error(log::str("matching: ", f->keypoints.size(), " keypoints but ", f->descriptors.rows,
                                       " descriptors; a tracking front-end (klt) has none to match"));
    }
    if (query.keypoints.empty() || train.keypoints.empty()) return {};
    if (query.binary != train.binary || query.descriptors.type() != train.descriptors.type() ||
        query.descriptors.cols != train.descriptors.cols)
        return make_error(log::str("matching: descriptors differ in kind (", query.descriptors.cols, " of type ",
                                   query.descriptors.type(), " against ", train.descriptors.cols, " of type ",
                                   train.descriptors.type(), "); both sides must come from one front-end"));
    const int expected = query.binary ? CV_8U : CV_32F;
    if (query.descriptors.type() != expected)
        return make_error(log::str("matching: ", query.binary ? "binary" : "float",
                                   " descriptors must be of OpenCV "
                                   "type ",
                                   expected, ", got ", query.descriptors.type()));
    return {};
}

void keep_one_match_per_train(std::vector<cv::DMatch>& matches) {
    std::sort(matches.begin(), matches.end(), [](const cv::DMatch& a, const cv::DMatch& b) {
        return a.trainIdx != b.trainIdx ? a.trainIdx < b.trainIdx : a.distance < b.distance;
    });
    matches.erase(std::unique(matches.begin(), matches.end(),
                              [](const cv::DMatch& a, const cv::DMatch& b) { return a.trainIdx == b.trainIdx; }),
                  matches.end());
    std::sort(matches.begin(), matches.end(),
              [](const cv::DMatch& a, const cv::DMatch& b) { return a.queryIdx < b.queryIdx; });
}

namespace {

/// Brute force for binary descriptors, on hamming_nearest: the same matches as OpenCV's BFMatcher, at a fraction of
/// its cost.
template <typename WithinLimit>
void match_binary_brute_force(const MatchingConfig& config, const Features& query, const Features& train,
                              const WithinLimit& within_limit, std::vector<cv::DMatch>& out) {
    std::vector<TwoNearest> forward, backward;
    const bool cross_check = config.filter != MatchFilter::ratio_test;
    hamming_nearest(query.descriptors, train.descriptors, forward, cross_check ? &backward : nullptr);
    for (int q = 0; q < static_cast<int>(forward.size()); ++q) {
        const TwoNearest& n = forward[static_cast<std::size_t>(q)];
        const cv::DMatch m(q, n.index, static_cast<float>(n.distance));
        if (!within_limit(m)) continue;
        if (cross_check) {
            if (backward[static_cast<std::size_t>(n.index)].index == q) out.push_back(m);
        } else if (n.second_distance == INT_MAX || m.distance < config.ratio * static_cast<float>(n.second_distance)) {
            // With a single neighbour (a one-feature train set) there is nothing to be confused with.
            out.push_back(m);
        }
    }
}

}  // namespace

Status DescriptorMatcher::match(const Features& query, const Features& train, std::vector<cv::DMatch>& out) const {
    out.clear();
    if (auto ok = check_matchable(query, train); !ok) return ok;
    if (query.keypoints.empty() || train.keypoints.empty()) return {};
    const auto within_limit = [this](const cv::DMatch& m) {
        return m.trainIdx >= 0 && (config_.max_distance <= 0 || m.distance <= config_.max_distance);
    };
    // Binary brute force is kuupvo's own; the table's OpenCV matchers do the rest.
    if (query.binary && config_.matcher == MatcherType::brute_force) {
        match_binary_brute_force(config_, query, train, within_limit, out);
        keep_one_match_per_train(out);
        return {};
    }
    const MatcherFactory* factory = nullptr;
    for (const auto& entry : kMatcherFactories)
        if (entry.type == config_.matcher) factory = &entry;
    try {
        const cv::Ptr<cv::DescriptorMatcher> matcher = factory->make(config_, query.binary);
        std::vector<std::vector<cv::DMatch>> forward;
        if (config_.filter == MatchFilter::ratio_test) {
            matcher->knnMatch(query.descriptors, train.descriptors, forward, 2);
            for (const auto& neighbours : forward) {
                if (neighbours.empty() || !within_limit(neighbours[0])) continue;
                // With a single neighbour (a one-feature train set) there is nothing to be confused with.
                if (neighbours.size() == 1 || neighbours[1].trainIdx < 0 ||
                    neighbours[0].distance < config_.ratio * neighbours[1].distance)
                    out.push_back(neighbours[0]);
            }
        } else {
            std::vector<std::vector<cv::DMatch>> backward;
            matcher->knnMatch(query.descriptors, train.descriptors, forward, 1);
            const cv::Ptr<cv::DescriptorMatcher> reverse = factory->make(config_, query.binary);
            reverse->knnMatch(train.descriptors, query.descriptors, backward, 1);
            for (const auto& neighbours : forward) {
                if (neighbours.empty() || !within_limit(neighbours[0])) continue;
                const auto& back = backward[static_cast<std::size_t>(neighbours[0].trainIdx)];
                if (!back.empty() && back[0].trainIdx == neighbours[0].queryIdx) out.push_back(neighbours[0]);
            }
        }
    } catch (const cv::Exception& e) {
        return make_error(std::string("matching: OpenCV failed: ") + e.what());
    }
    keep_one_match_per_train(out);
    return {};
}

}  // namespace kuupvo::vo
