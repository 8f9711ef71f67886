#include "vo/map/map.hpp"

#include <algorithm>

namespace kuupvo::vo {

Map::Map(int window_keyframes) : window_keyframes_(std::max(2, window_keyframes)) {}

KeyframeId Map::add_keyframe(const Pose& T_w_c) {
    while (static_cast<int>(keyframes_.size()) >= window_keyframes_) drop_oldest_keyframe();
    keyframes_.push_back(Keyframe{next_keyframe_id_, T_w_c});
    return next_keyframe_id_++;
}

PointId Map::add_point(const Eigen::Vector3d& p_w) {
    const PointId id = next_point_id_++;
    points_.emplace(id, MapPoint{id, p_w, {}});
    return id;
}

bool Map::add_observation(PointId point_id, KeyframeId keyframe_id, const Eigen::Vector3d& bearing) {
    MapPoint* p = point(point_id);
    if (!p || !keyframe(keyframe_id)) return false;
    p->observations.push_back(Observation{keyframe_id, bearing.normalized()});
    return true;
}

void Map::remove_point(PointId id) { points_.erase(id); }

void Map::clear() {
    keyframes_.clear();
    points_.clear();
}

Keyframe* Map::keyframe(KeyframeId id) {
    for (Keyframe& k : keyframes_)
        if (k.id == id) return &k;
    return nullptr;
}

const Keyframe* Map::keyframe(KeyframeId id) const { return const_cast<Map*>(this)->keyframe(id); }

MapPoint* Map::point(PointId id) {
    const auto it = points_.find(id);
    return it == points_.end() ? nullptr : &it->second;
}

const MapPoint* Map::point(PointId id) const { return const_cast<Map*>(this)->point(id); }

void Map::points_in_camera(KeyframeId id, std::vector<Eigen::Vector3d>& out) const {
    out.clear();
    const Keyframe* kf = keyframe(id);
    if (kf == nullptr) return;
    const Pose T_c_w = kf->T_w_c.inverse();
    for (const auto& [point_id, point] : points_) {
        const bool seen = std::any_of(point.observations.begin(), point.observations.end(),
                                      [id](const Observation& o) { return o.keyframe == id; });
        if (seen) out.push_back(T_c_w * point.p_w);
    }
}

void Map::drop_oldest_keyframe() {
    const KeyframeId gone = keyframes_.front().id;
    keyframes_.pop_front();
    for (auto it = points_.begin(); it != points_.end();) {
        auto& obs = it->second.observations;
        obs.erase(std::remove_if(obs.begin(), obs.end(), [gone](const Observation& o) { return o.keyframe == gone; }),
                  obs.end());
        it = obs.empty() ? points_.erase(it) : std::next(it);
    }
}

}  // namespace kuupvo::vo
