#include "tools/synth/drive.hpp"

#include <algorithm>
#include <cmath>

#include "tools/synth/random.hpp"
#include "tools/synth/terrain.hpp"

namespace kuupvo::synth {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr std::uint64_t kRandomDriveStream = 4;

/// Exact motion at constant speed and turn rate (a circular arc, a line or a turn on the spot).
PlanarState advance(const PlanarState& s, double speed, double yaw_rate, double dt) {
    PlanarState out = s;
    out.yaw = s.yaw + yaw_rate * dt;
    out.distance = s.distance + std::abs(speed) * dt;
    if (std::abs(yaw_rate) < 1e-12) {
        out.x = s.x + speed * dt * std::cos(s.yaw);
        out.y = s.y + speed * dt * std::sin(s.yaw);
    } else {
        const double r = speed / yaw_rate;
        out.x = s.x + r * (std::sin(out.yaw) - std::sin(s.yaw));
        out.y = s.y - r * (std::cos(out.yaw) - std::cos(s.yaw));
    }
    return out;
}

}  // namespace

void Drive::add(double speed, double yaw_rate, double duration) {
    const PlanarState start = end_state();
    segments_.push_back(Segment{end_s_, speed, yaw_rate, start});
    end_s_ += duration;
}

PlanarState Drive::end_state() const {
    if (segments_.empty()) return PlanarState{};
    const Segment& last = segments_.back();
    return advance(last.start, last.speed_mps, last.yaw_rate, end_s_ - last.start_s);
}

Result<Drive> Drive::plan(const TrajectoryParams& params, double duration_s, std::uint64_t seed) {
    Drive t;
    t.params_ = params;
    const double v = params.speed_mps;
    const double turn = params.turn_rate_deg_s * kPi / 180.0;
    Rng rng(seed, kRandomDriveStream);
    if (params.start_turn_deg != 0)
        t.add(0, std::copysign(turn, params.start_turn_deg), std::abs(params.start_turn_deg) * kPi / 180.0 / turn);
    while (t.end_s_ < duration_s || t.segments_.empty()) {
        switch (params.type) {
            case TrajectoryType::straight: t.add(v, 0, duration_s); break;
            case TrajectoryType::tank_turn: t.add(0, turn, duration_s); break;
            case TrajectoryType::square:
                t.add(v, 0, params.side_m / v);
                t.add(0, turn, (kPi / 2) / turn);
                break;
            case TrajectoryType::figure8:
                t.add(v, v / params.radius_m, 2 * kPi * params.radius_m / v);
                t.add(v, -v / params.radius_m, 2 * kPi * params.radius_m / v);
                break;
            case TrajectoryType::random: {
                // Drive a gentle arc, then now and again turn on the spot; far out, turn back towards the start.
                const double curvature = rng.uniform(-0.4, 0.4);  // [1/m]
                t.add(v, v * curvature, rng.uniform(2.0, 6.0));
                const PlanarState s = t.end_state();
                const double r = std::hypot(s.x, s.y);
                if (r > 8.0) {
                    double towards = std::atan2(-s.y, -s.x) - s.yaw;
                    towards = std::remainder(towards, 2 * kPi);
                    t.add(0, std::copysign(turn, towards), std::abs(towards) / turn);
                } else if (rng.uniform() < 0.4) {
                    const double angle = rng.uniform(30.0, 120.0) * kPi / 180.0;
                    t.add(0, rng.uniform() < 0.5 ? turn : -turn, angle / turn);
                }
                break;
            }
        }
    }
    // Path samples every 0.1 m (and at each segment start) for near_path and the extent check.
    for (const Segment& s : t.segments_) {
        const double end = std::min(t.end_s_, &s == &t.segments_.back() ? t.end_s_ : (&s + 1)->start_s);
        const double length = std::abs(s.speed_mps) * (end - s.start_s);
        const int n = std::max(1, static_cast<int>(std::ceil(length / 0.1)));
        for (int i = 0; i <= n; ++i) {
            const PlanarState p = advance(s.start, s.speed_mps, s.yaw_rate, (end - s.start_s) * i / n);
            t.path_samples_.emplace_back(p.x, p.y);
            t.max_radius_ = std::max(t.max_radius_, std::hypot(p.x, p.y));
        }
    }
    return t;
}

PlanarState Drive::state(double t) const {
    // The last segment that has started; times before the start hold the first pose.
    auto it = std::upper_bound(segments_.begin(), segments_.end(), t,
                               [](double time, const Segment& s) { return time < s.start_s; });
    const Segment& s = it == segments_.begin() ? segments_.front() : *(it - 1);
    return advance(s.start, s.speed_mps, s.yaw_rate, std::max(0.0, t - s.start_s));
}

bool Drive::near_path(double x, double y, double clearance) const {
    const double reach = clearance + 0.5 * std::hypot(params_.wheelbase_m, params_.track_m);
    const double reach2 = reach * reach;
    return std::any_of(path_samples_.begin(), path_samples_.end(), [&](const Eigen::Vector2d& p) {
        return (p.x() - x) * (p.x() - x) + (p.y() - y) * (p.y() - y) < reach2;
    });
}

Pose Drive::body_pose(double t, const Terrain& terrain) const {
    const PlanarState s = state(t);
    const Eigen::Vector3d forward(std::cos(s.yaw), std::sin(s.yaw), 0), left(-std::sin(s.yaw), std::cos(s.yaw), 0);
    const double hf = 0.5 * params_.wheelbase_m, ht = 0.5 * params_.track_m;
    auto wheel = [&](double f, double l) {
        return terrain.height(s.x + f * forward.x() + l * left.x(), s.y + f * forward.y() + l * left.y());
    };
    const double front_left = wheel(hf, ht), front_right = wheel(hf, -ht);
    const double rear_left = wheel(-hf, ht), rear_right = wheel(-hf, -ht);
    const double centre_z = 0.25 * (front_left + front_right + rear_left + rear_right);
    const double rise_forward = (front_left + front_right - rear_left - rear_right) / (2 * params_.wheelbase_m);
    const double rise_left = (front_left + rear_left - front_right - rear_right) / (2 * params_.track_m);
    const Eigen::Vector3d up(0, 0, 1);
    const Eigen::Vector3d x_b = (forward + rise_forward * up).normalized();
    const Eigen::Vector3d z_b = x_b.cross(left + rise_left * up).normalized();
    const Eigen::Vector3d y_b = z_b.cross(x_b);
    Eigen::Matrix3d r_w_b;
    r_w_b << x_b, y_b, z_b;
    return Pose(r_w_b, Eigen::Vector3d(s.x, s.y, centre_z));
}

Pose Drive::camera_pose(double t, const Terrain& terrain, const CameraParams& camera) const {
    const double pitch = camera.pitch_down_deg * kPi / 180.0;
    const double cp = std::cos(pitch), sp = std::sin(pitch);
    // Camera axes in the body frame: x right, y down, z along the optical axis (forward, pitched down).
    Eigen::Matrix3d r_b_c;
    r_b_c << 0, -sp, cp, -1, 0, 0, 0, -cp, -sp;
    const Pose body_from_camera(r_b_c, Eigen::Vector3d(camera.mount_forward_m, 0, camera.mount_height_m));
    return body_pose(t, terrain) * body_from_camera;
}

}  // namespace kuupvo::synth
