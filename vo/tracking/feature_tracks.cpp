#include "vo/tracking/feature_tracks.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "vo/features/grid_bucketing.hpp"

namespace kuupvo::vo {

namespace {
/// Side of the square cells within which a newborn track borrows the flow of the tracks around it [px]: small
/// enough that the depth, and so the flow, changes little across one, large enough to hold several tracks.
constexpr int kNeighbourCellPx = 64;
/// Fewer aged tracks than this in a cell give no guess: one odd track would lead the search astray.
constexpr std::size_t kMinNeighbours = 3;

int cell_of(const cv::Point2f& pixel, int cells_across) {
    return static_cast<int>(pixel.y) / kNeighbourCellPx * cells_across + static_cast<int>(pixel.x) / kNeighbourCellPx;
}
/// Orders (cell, flow) pairs by their cell.
constexpr auto by_cell = [](const auto& a, const auto& b) { return a.first < b.first; };
}  // namespace

FeatureTracks::FeatureTracks(FeatureFrontEnd& front_end, const DescriptorMatcher& matcher,
                             const MatchingConfig& matching, const CameraModel& camera, const GridConfig& grid,
                             double min_corner_distance_px)
    : front_end_(front_end),
      matcher_(matcher),
      guided_(matching),
      camera_(camera),
      grid_(grid),
      min_corner_distance_px_(min_corner_distance_px) {}

bool FeatureTracks::start_track(const cv::Point2f& pixel, std::vector<Track>& into) {
    const auto bearing = camera_.unproject(Eigen::Vector2d(pixel.x, pixel.y));
    if (!bearing) return false;
    Track track;
    track.pixel = pixel;
    track.bearing = *bearing;
    into.push_back(std::move(track));
    return true;
}

Status FeatureTracks::find(const cv::Mat& image, int max_tracks, const std::vector<cv::Point2f>& predicted) {
    features_found_ = 0;
    continued_ = 0;
    if (!predicted.empty() && predicted.size() != tracks_.size())
        return make_error("feature tracks: " + std::to_string(predicted.size()) + " predicted pixels for " +
                          std::to_string(tracks_.size()) + " tracks");
    if (tracking()) return flow(image, max_tracks, predicted);
    if (auto ok = front_end_.detect(image, cv::Mat(), found_); !ok) return ok;
    features_found_ = static_cast<int>(found_.keypoints.size());
    return {};
}

Status FeatureTracks::flow(const cv::Mat& image, int max_tracks, const std::vector<cv::Point2f>& predicted) {
    // Follow every track into the new image; the lost ones end. The tracker sees every image, also with no
    // tracks, as it keeps each one for the next.
    // A track born in the last frame has no flow of its own yet: it starts from the median flow of the older
    // tracks in its cell, as nearby points move alike, and without a guess where there are too few of them. It
    // spares most newborn tracks the search over every pyramid level, and more of them continue.
    const cv::Point2f none(std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::quiet_NaN());
    const int cells_across = image.cols / kNeighbourCellPx + 1;
    median_flow_per_cell(cells_across * (image.rows / kNeighbourCellPx + 1), cells_across);
    pixels_.clear();
    guesses_.clear();
    for (std::size_t i = 0; i < tracks_.size(); ++i) {
        const Track& t = tracks_[i];
        pixels_.push_back(t.pixel);
        if (!predicted.empty() && is_finite(predicted[i])) {
            guesses_.push_back(predicted[i]);
        } else if (t.age > 0) {
            guesses_.push_back(t.pixel + t.flow);
        } else {
            const cv::Point2f& flow = cell_flow_[static_cast<std::size_t>(cell_of(t.pixel, cells_across))];
            guesses_.push_back(is_finite(flow) ? t.pixel + flow : none);
        }
    }
    if (auto ok = front_end_.tracker()->track(image, pixels_, guesses_, flowed_); !ok) {
        tracks_.clear();
        return ok;
    }
    std::size_t kept = 0;
    for (std::size_t i = 0; i < tracks_.size(); ++i) {
        if (!flowed_.found[i]) continue;
        const cv::Point2f& p = flowed_.points[i];
        if (p.x < 0 || p.y < 0 || p.x > image.cols - 1 || p.y > image.rows - 1) continue;
        const auto bearing = camera_.unproject(Eigen::Vector2d(p.x, p.y));
        if (!bearing) continue;
        Track& t = tracks_[kept++];
        t = std::move(tracks_[i]);
        t.bearing = *bearing;
        t.flow = p - t.pixel;
        t.pixel = p;
        ++t.age;
    }
    tracks_.resize(kept);
    // Over the budget (load shedding lowered it): the oldest tracks stay, as they carry the map points.
    if (static_cast<int>(tracks_.size()) > max_tracks) {
        std::stable_sort(tracks_.begin(), tracks_.end(), [](const Track& a, const Track& b) { return a.age > b.age; });
        tracks_.resize(static_cast<std::size_t>(std::max(0, max_tracks)));
    }
    continued_ = static_cast<int>(tracks_.size());

    // Corners in the gaps between the tracks, strongest first, up to the budget.
    if (static_cast<int>(tracks_.size()) < max_tracks) {
        mask_.create(image.size(), CV_8UC1);
        mask_.setTo(255);
        const int radius = std::max(1, static_cast<int>(std::lround(min_corner_distance_px_)));
        for (const Track& t : tracks_) cv::circle(mask_, t.pixel, radius, cv::Scalar(0), cv::FILLED);
        if (auto ok = front_end_.detect(image, mask_, found_); !ok) return ok;
        features_found_ = static_cast<int>(found_.keypoints.size());
        // The grid's cap counts the tracks a cell already holds: the new corners go to the cells that lost theirs,
        // and a cell with little texture leaves its share of the budget unused instead of handing it to a crowded
        // one (which only costs flow: much of it at 1280x720 with the fisheye, where the sky fills the top cells).
        const int cap = grid_.enabled ? grid_cell_cap(grid_, max_tracks) : max_tracks;
        tracks_in_cell_.assign(grid_.enabled ? static_cast<std::size_t>(grid_.cols * grid_.rows) : 1, 0);
        const auto cell_of_pixel = [&](const cv::Point2f& p) {
            return static_cast<std::size_t>(grid_.enabled ? grid_cell(p, image.size(), grid_) : 0);
        };
        for (const Track& t : tracks_) ++tracks_in_cell_[cell_of_pixel(t.pixel)];
        for (const cv::KeyPoint& k : found_.keypoints) {
            if (static_cast<int>(tracks_.size()) >= max_tracks) break;
            int& in_cell = tracks_in_cell_[cell_of_pixel(k.pt)];
            if (in_cell < cap && start_track(k.pt, tracks_)) ++in_cell;
        }
    }
    features_found_ = std::max(features_found_, static_cast<int>(tracks_.size()));
    return {};
}

void FeatureTracks::median_flow_per_cell(int cells, int cells_across) {
    cell_flows_.clear();
    for (const Track& t : tracks_)
        if (t.age > 0) cell_flows_.emplace_back(cell_of(t.pixel, cells_across), t.flow);
    std::sort(cell_flows_.begin(), cell_flows_.end(), by_cell);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    cell_flow_.assign(static_cast<std::size_t>(cells), cv::Point2f(nan, nan));
    for (auto first = cell_flows_.begin(); first != cell_flows_.end();) {
        const auto last = std::upper_bound(first, cell_flows_.end(), *first, by_cell);
        const auto n = static_cast<std::size_t>(last - first);
        if (n >= kMinNeighbours) {
            flow_x_.clear();
            flow_y_.clear();
            for (auto it = first; it != last; ++it) {
                flow_x_.push_back(it->second.x);
                flow_y_.push_back(it->second.y);
            }
            // The median of each component: robust to the odd track that flowed onto something else.
            std::nth_element(flow_x_.begin(), flow_x_.begin() + n / 2, flow_x_.end());
            std::nth_element(flow_y_.begin(), flow_y_.begin() + n / 2, flow_y_.end());
            cell_flow_[static_cast<std::size_t>(first->first)] = cv::Point2f(flow_x_[n / 2], flow_y_[n / 2]);
        }
        first = last;
    }
}

Status FeatureTracks::associate(const std::vector<cv::Point2f>& predicted) {
    if (tracking()) return {};
    if (predicted.size() != tracks_.size())
        return make_error("feature tracks: " + std::to_string(predicted.size()) + " predicted pixels for " +
                          std::to_string(tracks_.size()) + " tracks");
    const int n_found = static_cast<int>(found_.keypoints.size());
    std::vector<int> feature_of_track(tracks_.size(), -1);
    std::vector<unsigned char> feature_taken(static_cast<std::size_t>(n_found), 0);
    if (!tracks_.empty() && n_found > 0) {
        // Guided: each track searches a window around its prediction, or around its pixel.
        pixels_.clear();
        for (std::size_t i = 0; i < tracks_.size(); ++i)
            pixels_.push_back(is_finite(predicted[i]) ? predicted[i] : tracks_[i].pixel);
        if (auto ok = guided_.match(descriptors_, pixels_, found_, matches_); !ok) return ok;
        for (const cv::DMatch& m : matches_) {
            if (feature_taken[m.trainIdx]) continue;
            feature_taken[m.trainIdx] = 1;
            feature_of_track[m.queryIdx] = m.trainIdx;
        }
        // Descriptor matching for the tracks still without a feature, against the features still free.
        std::vector<int> query_track, train_feature;
        track_features_.keypoints.clear();
        track_features_.binary = found_.binary;
        cv::Mat query_rows, train_rows;
        for (std::size_t i = 0; i < tracks_.size(); ++i) {
            if (feature_of_track[i] >= 0) continue;
            query_track.push_back(static_cast<int>(i));
            query_rows.push_back(descriptors_.row(static_cast<int>(i)));
        }
        Features free_features;
        free_features.binary = found_.binary;
        for (int j = 0; j < n_found; ++j) {
            if (feature_taken[j]) continue;
            train_feature.push_back(j);
            free_features.keypoints.push_back(found_.keypoints[j]);
            train_rows.push_back(found_.descriptors.row(j));
        }
        if (!query_track.empty() && !train_feature.empty()) {
            track_features_.descriptors = query_rows;
            track_features_.keypoints.resize(query_track.size());
            free_features.descriptors = train_rows;
            if (auto ok = matcher_.match(track_features_, free_features, matches_); !ok) return ok;
            for (const cv::DMatch& m : matches_) {
                const int j = train_feature[m.trainIdx];
                if (feature_taken[j]) continue;
                feature_taken[j] = 1;
                feature_of_track[query_track[m.queryIdx]] = j;
            }
        }
    }

    // Continue the matched tracks, end the others, start tracks from the free features.
    std::vector<Track> next;
    next.reserve(static_cast<std::size_t>(n_found));
    cv::Mat next_descriptors;
    for (std::size_t i = 0; i < tracks_.size(); ++i) {
        const int j = feature_of_track[i];
        if (j < 0) continue;
        const cv::Point2f& p = found_.keypoints[j].pt;
        const auto bearing = camera_.unproject(Eigen::Vector2d(p.x, p.y));
        if (!bearing) continue;
        Track& t = next.emplace_back(std::move(tracks_[i]));
        t.bearing = *bearing;
        t.flow = p - t.pixel;
        t.pixel = p;
        ++t.age;
        next_descriptors.push_back(found_.descriptors.row(j));
    }
    continued_ = static_cast<int>(next.size());
    for (int j = 0; j < n_found; ++j) {
        if (feature_taken[j]) continue;
        if (start_track(found_.keypoints[j].pt, next)) next_descriptors.push_back(found_.descriptors.row(j));
    }
    tracks_ = std::move(next);
    descriptors_ = next_descriptors;
    return {};
}

void FeatureTracks::remove(const std::vector<unsigned char>& drop) {
    std::size_t kept = 0;
    cv::Mat kept_descriptors;
    for (std::size_t i = 0; i < tracks_.size(); ++i) {
        if (i < drop.size() && drop[i]) continue;
        if (!descriptors_.empty()) kept_descriptors.push_back(descriptors_.row(static_cast<int>(i)));
        if (kept != i) tracks_[kept] = std::move(tracks_[i]);
        ++kept;
    }
    tracks_.resize(kept);
    descriptors_ = kept_descriptors;
}

void FeatureTracks::clear() {
    tracks_.clear();
    descriptors_.release();
    if (tracking()) front_end_.tracker()->forget();
    features_found_ = 0;
    continued_ = 0;
}

}  // namespace kuupvo::vo
