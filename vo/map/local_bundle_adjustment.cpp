#include "vo/map/local_bundle_adjustment.hpp"

#include <array>
#include <cmath>
#include <unordered_map>
#include <vector>

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include "vo/map/bearing_cost.hpp"

namespace kuupvo::vo {
namespace {

using CameraBlock = std::array<double, 6>;

CameraBlock to_block(const Pose& T_w_c) {
    const Pose T_c_w = T_w_c.inverse();
    const Eigen::AngleAxisd aa(T_c_w.rotation());
    const Eigen::Vector3d r = aa.angle() * aa.axis();
    return {r.x(), r.y(), r.z(), T_c_w.translation().x(), T_c_w.translation().y(), T_c_w.translation().z()};
}

/// T_c_w of a camera block.
Pose camera_from_world(const CameraBlock& b) {
    const Eigen::Vector3d r(b[0], b[1], b[2]);
    const double angle = r.norm();
    const Eigen::Quaterniond q = angle < 1e-15 ? Eigen::Quaterniond::Identity()
                                               : Eigen::Quaterniond(Eigen::AngleAxisd(angle, r / angle));
    return Pose(q, Eigen::Vector3d(b[3], b[4], b[5]));
}

/// T_c_w of every camera block, converted once for all the observations that use it.
std::unordered_map<KeyframeId, Pose> cameras_from_world(const std::unordered_map<KeyframeId, CameraBlock>& cameras) {
    std::unordered_map<KeyframeId, Pose> poses;
    for (const auto& [id, block] : cameras) poses.emplace(id, camera_from_world(block));
    return poses;
}

/// The chord between the predicted and the observed unit bearing, times the focal length: about the angular error
/// in pixels, and defined all around the sphere (the solver's tangent-plane residual is not, past 90 degrees).
double observation_error_px(const Pose& T_c_w, const Eigen::Vector3d& p_w, const Eigen::Vector3d& bearing,
                            double focal_px) {
    const Eigen::Vector3d p_c = T_c_w * p_w;
    const double norm = p_c.norm();
    if (!(norm > 1e-9)) return 1e9;
    return focal_px * (p_c / norm - bearing.normalized()).norm();
}

/// The centre c = -R^T t of a camera block (angle-axis w and t of T_c_w); R^T is the rotation by -w.
template <typename T>
void camera_centre(const T* block, T* centre) {
    const T minus_w[3] = {-block[0], -block[1], -block[2]};
    T rotated[3];
    ceres::AngleAxisRotatePoint(minus_w, block + 3, rotated);
    for (int i = 0; i < 3; ++i) centre[i] = -rotated[i];
}

/// The length of the path through the camera centres of `blocks`, in their order.
template <typename T>
T path_length(T const* const* blocks, int cameras) {
    using std::sqrt;
    T length(0.0), previous[3], centre[3];
    for (int k = 0; k < cameras; ++k) {
        camera_centre(blocks[k], centre);
        if (k > 0) {
            const T dx = centre[0] - previous[0], dy = centre[1] - previous[1], dz = centre[2] - previous[2];
            // The floor keeps the derivative finite where two centres coincide (keyframes of an in-place turn).
            length += sqrt(dx * dx + dy * dy + dz * dz + T(1e-24));
        }
        for (int i = 0; i < 3; ++i) previous[i] = centre[i];
    }
    return length;
}

/// vo.ba.hold_window_scale: the window's path length relative to its length before the adjustment, less one, times
/// the stiffness (in pixels, as the bearing residuals). Bearings cannot see the scale; only the fixed pair's baseline
/// sets it otherwise, and that baseline may be short and carries the errors of the adjustments before it. When the
/// window slid off a keyframe, the pair's scale could then rescale every free keyframe at once (6.7 % in one step,
/// a 2.1-unit jump, on a 300-frame pinhole square drive).
struct WindowScaleCost {
    double initial_length;
    double stiffness_px;
    int cameras;

    template <typename T>
    bool operator()(T const* const* blocks, T* residual) const {
        residual[0] = T(stiffness_px) * (path_length(blocks, cameras) / T(initial_length) - T(1.0));
        return true;
    }
};

}  // namespace

Result<BundleAdjustmentReport> adjust_local_window(Map& map, const BundleAdjustmentConfig& config, double focal_px) {
    BundleAdjustmentReport report;
    const auto& keyframes = map.keyframes();
    std::unordered_map<KeyframeId, CameraBlock> cameras;
    for (const Keyframe& k : keyframes) cameras.emplace(k.id, to_block(k.T_w_c));
    report.keyframes = static_cast<int>(keyframes.size());

    // Points with two or more observations constrain the poses; the rest wait for a second view.
    struct PointBlock {
        PointId id;
        std::array<double, 3> p;
    };
    std::vector<PointBlock> point_blocks;
    for (const auto& [id, point] : map.points())
        if (point.observations.size() >= 2) point_blocks.push_back({id, {point.p_w.x(), point.p_w.y(), point.p_w.z()}});
    if (point_blocks.empty() || keyframes.size() < 2) return report;

    const std::unordered_map<KeyframeId, Pose> initial_T_c_w = cameras_from_world(cameras);
    ceres::Problem problem;
    ceres::LossFunction* loss = new ceres::HuberLoss(config.huber_px);  // owned by the problem
    double initial_sq = 0;
    for (PointBlock& block : point_blocks) {
        const Eigen::Vector3d p_w(block.p[0], block.p[1], block.p[2]);
        for (const Observation& o : map.point(block.id)->observations) {
            CameraBlock& camera = cameras.at(o.keyframe);
            const double e = observation_error_px(initial_T_c_w.at(o.keyframe), p_w, o.bearing, focal_px);
            // 90 degrees or more off (a chord of sqrt(2)): outside the residual's domain, and removed below.
            if (!(e < std::sqrt(2.0) * focal_px)) continue;
            problem.AddResidualBlock(new TangentBearingCost(o.bearing, focal_px), loss, camera.data(), block.p.data());
            initial_sq += e * e;
            ++report.observations;
        }
    }
    if (report.observations == 0) return report;
    report.points = static_cast<int>(point_blocks.size());
    const int fixed = std::min(config.fixed_keyframes, static_cast<int>(keyframes.size()));
    std::vector<double*> in_problem;
    for (int k = 0; k < static_cast<int>(keyframes.size()); ++k) {
        double* block = cameras.at(keyframes[static_cast<std::size_t>(k)].id).data();
        if (!problem.HasParameterBlock(block)) continue;
        if (k < fixed) problem.SetParameterBlockConstant(block);
        in_problem.push_back(block);
    }
    // The newest keyframe is on the path too: its pose was tracked against the window's points, so it carries
    // their scale (leaving it out did worse: 24 short drives, worst 0.23 -> 0.52 % of the path; KITTI with ORB
    // 0.045 -> 0.154 m).
    const int adjusted_cameras = static_cast<int>(in_problem.size());
    const double initial_length =
        config.hold_window_scale ? path_length<double>(in_problem.data(), adjusted_cameras) : 0.0;
    if (initial_length > 1e-9) {
        auto* cost = new ceres::DynamicAutoDiffCostFunction<WindowScaleCost, 6>(
            new WindowScaleCost{initial_length, config.window_scale_stiffness_px, adjusted_cameras});
        for (int k = 0; k < adjusted_cameras; ++k) cost->AddParameterBlock(6);
        cost->SetNumResiduals(1);
        problem.AddResidualBlock(cost, nullptr, in_problem);
    }

    ceres::Solver::Options options;
    options.linear_solver_type = ceres::DENSE_SCHUR;
    options.max_num_iterations = config.max_iterations;
    options.num_threads = 1;
    options.logging_type = ceres::SILENT;
    options.minimizer_progress_to_stdout = false;
    ceres::Solver::Summary summary;
    ceres::Solve(options, &problem, &summary);
    if (summary.termination_type == ceres::FAILURE)
        return make_error("local bundle adjustment failed: " + summary.message);
    report.iterations = static_cast<int>(summary.iterations.size());
    report.initial_rms_px = std::sqrt(initial_sq / report.observations);

    // Write back, then drop what still does not fit.
    const std::unordered_map<KeyframeId, Pose> final_T_c_w = cameras_from_world(cameras);
    for (const Keyframe& k : keyframes) map.keyframe(k.id)->T_w_c = final_T_c_w.at(k.id).inverse();
    double final_sq = 0;
    int kept = 0;
    for (const PointBlock& block : point_blocks) {
        MapPoint* point = map.point(block.id);
        point->p_w = Eigen::Vector3d(block.p[0], block.p[1], block.p[2]);
        auto& obs = point->observations;
        for (auto it = obs.begin(); it != obs.end();) {
            const double e = observation_error_px(final_T_c_w.at(it->keyframe), point->p_w, it->bearing, focal_px);
            if (e > config.outlier_px) {
                it = obs.erase(it);
                ++report.removed_observations;
            } else {
                final_sq += e * e;
                ++kept;
                ++it;
            }
        }
        if (obs.empty()) map.remove_point(block.id);
    }
    report.final_rms_px = kept > 0 ? std::sqrt(final_sq / kept) : 0.0;
    return report;
}

}  // namespace kuupvo::vo
