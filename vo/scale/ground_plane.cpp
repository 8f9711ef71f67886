#include "vo/scale/ground_plane.hpp"

#include <cmath>
#include <random>

#include <Eigen/Eigenvalues>

#include "vo/motion/bearing_geometry.hpp"

namespace kuupvo::vo {

namespace {

struct Plane {
    Eigen::Vector3d normal;  // unit, pointing up (towards the camera)
    double height;           // the camera's distance above it: normal . p + height = 0 on the plane
};

double distance_to(const Plane& plane, const Eigen::Vector3d& p) {
    return std::abs(plane.normal.dot(p) + plane.height);
}

/// Least-squares plane through `points` (the smallest eigenvector of their scatter), oriented like `up`.
std::optional<Plane> least_squares_plane(const std::vector<const Eigen::Vector3d*>& points, const Eigen::Vector3d& up) {
    if (points.size() < 3) return std::nullopt;
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3d* p : points) centroid += *p;
    centroid /= static_cast<double>(points.size());
    Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
    for (const Eigen::Vector3d* p : points) scatter += (*p - centroid) * (*p - centroid).transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(scatter);
    if (solver.info() != Eigen::Success) return std::nullopt;
    Eigen::Vector3d normal = solver.eigenvectors().col(0);
    if (normal.dot(up) < 0) normal = -normal;
    return Plane{normal, -normal.dot(centroid)};
}

}  // namespace

Eigen::Vector3d camera_up(double pitch_down_deg) {
    const double pitch = deg_to_rad(pitch_down_deg);
    return Eigen::Vector3d(0, -std::cos(pitch), -std::sin(pitch));
}

GroundPlaneFitter::GroundPlaneFitter(const CameraHeightScaleConfig& config, double pitch_down_deg)
    : config_(config), up_c_(camera_up(pitch_down_deg)) {}

std::optional<GroundPlane> GroundPlaneFitter::fit(const std::vector<Eigen::Vector3d>& points_c) {
    // Ground candidates: in front of the camera and seen at least min_below_horizon_deg below the horizon.
    const double min_sine = std::sin(deg_to_rad(config_.min_below_horizon_deg));
    candidates_.clear();
    for (const Eigen::Vector3d& p : points_c) {
        const double range = p.norm();
        if (p.z() <= 0 || range <= 0) continue;
        if (-p.dot(up_c_) / range >= min_sine) candidates_.push_back(p);
    }
    const int n = static_cast<int>(candidates_.size());
    if (n < config_.min_points) return std::nullopt;

    // RANSAC on three points. The inlier threshold is relative to each hypothesis' own height, since the map has
    // no unit; a hypothesis tilted more than max_tilt_deg from the mount's up is not ground.
    const double min_cos_tilt = std::cos(deg_to_rad(config_.max_tilt_deg));
    std::mt19937 random(12345u);  // fixed seed: the same keyframe always gives the same plane
    std::uniform_int_distribution<int> pick(0, n - 1);
    std::optional<Plane> best;
    int best_inliers = 0;
    for (int it = 0; it < config_.iterations; ++it) {
        const Eigen::Vector3d& a = candidates_[static_cast<std::size_t>(pick(random))];
        const Eigen::Vector3d& b = candidates_[static_cast<std::size_t>(pick(random))];
        const Eigen::Vector3d& c = candidates_[static_cast<std::size_t>(pick(random))];
        Eigen::Vector3d normal = (b - a).cross(c - a);
        if (normal.norm() < 1e-12) continue;
        normal.normalize();
        if (normal.dot(up_c_) < 0) normal = -normal;
        if (normal.dot(up_c_) < min_cos_tilt) continue;
        const Plane plane{normal, -normal.dot(a)};
        if (plane.height <= 0) continue;  // the camera must be above its ground
        const double threshold = config_.inlier_distance * plane.height;
        int inliers = 0;
        for (const Eigen::Vector3d& p : candidates_) inliers += distance_to(plane, p) < threshold;
        if (inliers > best_inliers) {
            best_inliers = inliers;
            best = plane;
        }
    }
    if (!best || best_inliers < config_.min_points) return std::nullopt;

    // Two refinements on the inliers of the latest plane.
    Plane plane = *best;
    std::vector<const Eigen::Vector3d*> inliers;
    for (int round = 0; round < 2; ++round) {
        inliers.clear();
        const double threshold = config_.inlier_distance * plane.height;
        for (const Eigen::Vector3d& p : candidates_)
            if (distance_to(plane, p) < threshold) inliers.push_back(&p);
        const auto refined = least_squares_plane(inliers, up_c_);
        if (!refined || refined->height <= 0 || refined->normal.dot(up_c_) < min_cos_tilt) break;
        plane = *refined;
    }
    inliers.clear();
    double sum_squares = 0;
    for (const Eigen::Vector3d& p : candidates_) {
        const double d = distance_to(plane, p);
        if (d >= config_.inlier_distance * plane.height) continue;
        inliers.push_back(&p);
        sum_squares += d * d;
    }
    if (static_cast<int>(inliers.size()) < config_.min_points) return std::nullopt;
    GroundPlane ground;
    ground.normal_c = plane.normal;
    ground.height = plane.height;
    ground.candidates = n;
    ground.inliers = static_cast<int>(inliers.size());
    ground.rms = std::sqrt(sum_squares / static_cast<double>(inliers.size()));
    return ground;
}

}  // namespace kuupvo::vo
