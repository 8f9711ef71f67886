#pragma once
// The local map: a sliding window of recent keyframes and the 3D points they observe. Points are triangulated at
// keyframes (vo/motion/bearing_geometry.hpp) and refined with the poses by the local bundle adjustment
// (local_bundle_adjustment.hpp). When a keyframe leaves the window its observations go with it, and points no
// keyframe in the window observes any more are dropped.
//
// At a keyframe:  id = map.add_keyframe(T_w_c);  p = map.add_point(p_w);  map.add_observation(p, id, bearing);
// Per frame, tracking reads map.points() (or the ids it kept from the last frame) and map.point(id).
#include <cstdint>
#include <deque>
#include <limits>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

#include "common/pose.hpp"

namespace kuupvo::vo {

using KeyframeId = std::uint64_t;
using PointId = std::uint64_t;
/// No map point: a feature or track without one.
inline constexpr PointId kNoPoint = std::numeric_limits<PointId>::max();

struct Observation {
    KeyframeId keyframe = 0;
    Eigen::Vector3d bearing = Eigen::Vector3d::UnitZ();  ///< unit bearing of the point in that keyframe's camera
};

struct MapPoint {
    PointId id = 0;
    Eigen::Vector3d p_w = Eigen::Vector3d::Zero();  ///< position in the world frame (the first camera's)
    std::vector<Observation> observations;          ///< by keyframes still in the window
};

struct Keyframe {
    KeyframeId id = 0;
    Pose T_w_c;  ///< camera -> world
};

class Map {
public:
    /// `window_keyframes`: how many keyframes the map keeps (at least 2).
    explicit Map(int window_keyframes);

    /// Appends a keyframe; the oldest one leaves once the window is full.
    KeyframeId add_keyframe(const Pose& T_w_c);
    PointId add_point(const Eigen::Vector3d& p_w);
    /// False when the point or the keyframe is not in the map.
    bool add_observation(PointId point, KeyframeId keyframe, const Eigen::Vector3d& bearing);
    void remove_point(PointId point);
    /// Drops everything, as after a firewall reset; ids keep counting up.
    void clear();

    const std::deque<Keyframe>& keyframes() const { return keyframes_; }
    Keyframe* keyframe(KeyframeId id);
    const Keyframe* keyframe(KeyframeId id) const;
    const std::unordered_map<PointId, MapPoint>& points() const { return points_; }
    MapPoint* point(PointId id);
    const MapPoint* point(PointId id) const;
    int window_keyframes() const { return window_keyframes_; }
    /// The points keyframe `id` observes, in its camera frame, into `out` (cleared first; empty for an unknown id).
    void points_in_camera(KeyframeId id, std::vector<Eigen::Vector3d>& out) const;

private:
    void drop_oldest_keyframe();

    int window_keyframes_;
    std::deque<Keyframe> keyframes_;
    std::unordered_map<PointId, MapPoint> points_;
    KeyframeId next_keyframe_id_ = 0;
    PointId next_point_id_ = 0;
};

}  // namespace kuupvo::vo
