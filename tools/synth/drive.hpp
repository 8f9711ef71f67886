#pragma once
// The rover's drive: a list of segments of constant speed and turn rate (an in-place tank turn is speed 0), laid
// on the terrain so that the rover follows its height and tilt. Everything is a closed-form function of time, so
// poses between frames (for motion blur) are as exact as the frames' own.
#include <cstdint>
#include <vector>

#include "common/pose.hpp"
#include "common/result.hpp"
#include "tools/synth/synth_params.hpp"

namespace kuupvo::synth {

class Terrain;

/// Position and heading of the rover on the ground plane, and the distance its centre has travelled.
struct PlanarState {
    double x = 0, y = 0;  ///< [m], world frame
    double yaw = 0;       ///< heading, counter-clockwise from world +x [rad]
    double distance = 0;  ///< path length driven so far [m]; in-place turns add nothing
};

class Drive {
public:
    /// Plans the drive for `duration_s` seconds; `random` draws from `seed`.
    static Result<Drive> plan(const TrajectoryParams& params, double duration_s, std::uint64_t seed);

    PlanarState state(double t) const;
    /// Rover body (x forward, y left, z up) to world, standing on the terrain on its four wheels.
    Pose body_pose(double t, const Terrain& terrain) const;
    /// Camera to world for a camera mounted as `camera` says on the rover body.
    Pose camera_pose(double t, const Terrain& terrain, const CameraParams& camera) const;

    /// Largest distance of the path from the origin [m].
    double max_radius() const { return max_radius_; }
    /// True when (x, y) is within `clearance` of the path (the rover's footprint included).
    bool near_path(double x, double y, double clearance) const;

private:
    struct Segment {
        double start_s, speed_mps, yaw_rate;
        PlanarState start;
    };
    Drive() = default;
    void add(double speed, double yaw_rate, double duration);
    PlanarState end_state() const;

    TrajectoryParams params_;
    std::vector<Segment> segments_;
    double end_s_ = 0;
    double max_radius_ = 0;
    std::vector<Eigen::Vector2d> path_samples_;  ///< every 0.1 m along the path, for near_path
};

}  // namespace kuupvo::synth
