#include "vo/map/local_bundle_adjustment.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <unordered_map>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Dense>

#include "vo/map/bearing_cost.hpp"
#include "vo/motion/bearing_geometry.hpp"

namespace kuupvo::vo {
namespace {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Matrix63 = Eigen::Matrix<double, 6, 3>;

/// The chord between the predicted and the observed unit bearing, times the focal length: about the angular error
/// in pixels, and defined all around the sphere (the solver's tangent-plane residual is not, past 90 degrees).
double observation_error_px(const Pose& T_c_w, const Eigen::Vector3d& p_w, const Eigen::Vector3d& bearing,
                            double focal_px) {
    const Eigen::Vector3d p_c = T_c_w * p_w;
    const double norm = p_c.norm();
    if (!(norm > 1e-9)) return 1e9;
    return focal_px * (p_c / norm - bearing.normalized()).norm();
}

/// The Huber loss of a squared residual norm (Ceres's convention: rho(s) = s inside, 2 h sqrt(s) - h^2 outside),
/// and its derivative, the weight of the residual in the normal equations.
double huber(double squared_norm, double threshold) {
    const double h2 = threshold * threshold;
    return squared_norm <= h2 ? squared_norm : 2 * threshold * std::sqrt(squared_norm) - h2;
}
double huber_weight(double squared_norm, double threshold) {
    return squared_norm <= threshold * threshold ? 1.0 : threshold / std::sqrt(squared_norm);
}

// The small products below are written out: inside the solver's loops GCC at -O2 no longer inlined Eigen's
// expression templates for them (a block constructor called for every product), and they cost more than all the
// rest of the adjustment.

/// a += w * J^T K, for two-row J and K.
template <int N, int M>
void add_weighted_inner(Eigen::Matrix<double, N, M>& a, double w, const Eigen::Matrix<double, 2, N>& J,
                        const Eigen::Matrix<double, 2, M>& K) {
    for (int i = 0; i < N; ++i) {
        const double j0 = w * J(0, i), j1 = w * J(1, i);
        for (int k = 0; k < M; ++k) a(i, k) += j0 * K(0, k) + j1 * K(1, k);
    }
}

/// out = A B^T for 6x3 A and B.
void multiply_transposed(const Matrix63& A, const Matrix63& B, Matrix6d& out) {
    for (int i = 0; i < 6; ++i)
        for (int k = 0; k < 6; ++k) out(i, k) = A(i, 0) * B(k, 0) + A(i, 1) * B(k, 1) + A(i, 2) * B(k, 2);
}

/// out = A M for 6x3 A and 3x3 M.
void multiply(const Matrix63& A, const Eigen::Matrix3d& M, Matrix63& out) {
    for (int i = 0; i < 6; ++i)
        for (int k = 0; k < 3; ++k) out(i, k) = A(i, 0) * M(0, k) + A(i, 1) * M(1, k) + A(i, 2) * M(2, k);
}

/// The window as the solver sees it: cameras (T_c_w) in the map's keyframe order, the oldest ones fixed; points
/// with their observations side by side, so that each point's block of the normal equations is formed at once.
struct Window {
    struct Observation {
        int camera;
        TangentBearingResidual residual;
        int free_camera = -1;  // the camera's place among the free ones, -1 where fixed
    };
    struct Point {
        PointId id;
        Eigen::Vector3d p_w;
        int first = 0, count = 0;  // its observations
    };
    std::vector<KeyframeId> keyframes;
    std::vector<Pose> T_c_w;
    std::vector<int> free_index;  // per camera: its place among the free ones, -1 where fixed
    int free = 0;
    std::vector<Point> points;
    std::vector<Observation> observations;
};

/// The camera centre -R^T t of T_c_w.
Eigen::Vector3d centre(const Pose& T_c_w) { return -(T_c_w.rotation().conjugate() * T_c_w.translation()); }

/// The length of the path through the centres of cameras T_c_w (the window's, or a trial step's), in their order,
/// and where asked for, its derivative by each free camera's left update (d / dw is nil: a left rotation turns the
/// camera about its own centre; the centre moves by -R^T dv).
double path_length(const std::vector<Pose>& T_c_w, const Window& w, Eigen::VectorXd* gradient) {
    const int n = static_cast<int>(T_c_w.size());
    std::vector<Eigen::Vector3d> centres;
    for (const Pose& T : T_c_w) centres.push_back(centre(T));
    double length = 0;
    std::vector<Eigen::Vector3d> d_length_d_centre(static_cast<std::size_t>(n), Eigen::Vector3d::Zero());
    for (int k = 1; k < n; ++k) {
        const Eigen::Vector3d d = centres[static_cast<std::size_t>(k)] - centres[static_cast<std::size_t>(k - 1)];
        // The floor keeps the derivative finite where two centres coincide (keyframes of an in-place turn).
        const double segment = std::sqrt(d.squaredNorm() + 1e-24);
        length += segment;
        d_length_d_centre[static_cast<std::size_t>(k)] += d / segment;
        d_length_d_centre[static_cast<std::size_t>(k - 1)] -= d / segment;
    }
    if (gradient != nullptr) {
        gradient->setZero(6 * w.free);
        for (int k = 0; k < n; ++k) {
            const int f = w.free_index[static_cast<std::size_t>(k)];
            if (f < 0) continue;
            const Eigen::Vector3d& d_length = d_length_d_centre[static_cast<std::size_t>(k)];
            gradient->segment<3>(6 * f + 3) = -(T_c_w[static_cast<std::size_t>(k)].rotation_matrix() * d_length);
        }
    }
    return length;
}

/// Levenberg-Marquardt on the window, with the points eliminated (Schur complement): each step solves a dense
/// system of six unknowns per free camera. Ceres's strategy and defaults: the damping is 1 / trust radius (10^4 at
/// first) times the normal matrix's clamped diagonal; a step is taken where the cost falls by at least a thousandth
/// of the linear model's prediction; iterations count the steps tried; it has converged when a step lowers the cost
/// by less than a millionth of it. The Huber loss enters as each residual's weight (iteratively reweighted).
class WindowSolver {
public:
    WindowSolver(Window& window, const BundleAdjustmentConfig& config, double initial_length)
        : w_(window), config_(config), initial_length_(initial_length) {}

    /// Returns the iterations tried.
    int solve() {
        double cost = 0;
        if (!evaluate_cost(w_.T_c_w, point_positions(), cost)) return 0;
        double damping = 1e-4, damping_growth = 2;
        int iteration = 0;
        while (iteration < config_.max_iterations) {
            linearise();
            bool converged = false;
            while (iteration < config_.max_iterations) {
                ++iteration;
                double predicted = 0;
                if (!step(damping, predicted)) {
                    damping *= damping_growth;
                    damping_growth *= 2;
                    continue;
                }
                std::vector<Pose> cameras = w_.T_c_w;
                std::vector<Eigen::Vector3d> points = point_positions();
                for (std::size_t k = 0; k < cameras.size(); ++k) {
                    const int f = w_.free_index[k];
                    if (f >= 0) cameras[k] = exp_se3_left(camera_step_.segment<6>(6 * f), cameras[k]);
                }
                for (std::size_t j = 0; j < points.size(); ++j) points[j] += point_step_[j];
                double trial_cost = 0;
                const bool valid = evaluate_cost(cameras, points, trial_cost);
                const double ratio = valid && predicted > 0 ? (cost - trial_cost) / predicted : -1;
                if (ratio < 1e-3) {
                    damping *= damping_growth;
                    damping_growth *= 2;
                    continue;
                }
                w_.T_c_w = std::move(cameras);
                for (std::size_t j = 0; j < points.size(); ++j) w_.points[j].p_w = points[j];
                const double decrease = cost - trial_cost;
                cost = trial_cost;
                damping *= std::max(1.0 / 3.0, 1.0 - std::pow(2 * ratio - 1, 3));
                damping_growth = 2;
                converged = decrease < 1e-6 * cost || step_norm_ < 1e-8 * (state_norm_ + 1e-8);
                break;
            }
            if (converged) break;
        }
        return iteration;
    }

private:
    std::vector<Eigen::Vector3d> point_positions() const {
        std::vector<Eigen::Vector3d> p;
        p.reserve(w_.points.size());
        for (const auto& point : w_.points) p.push_back(point.p_w);
        return p;
    }

    /// Half the sum of the robust squared residuals and of the squared scale prior; false where a residual is not
    /// defined there.
    bool evaluate_cost(const std::vector<Pose>& cameras, const std::vector<Eigen::Vector3d>& points,
                       double& cost) const {
        cost = 0;
        Eigen::Vector2d r;
        for (std::size_t j = 0; j < w_.points.size(); ++j) {
            const auto& point = w_.points[j];
            for (int o = point.first; o < point.first + point.count; ++o) {
                const auto& obs = w_.observations[static_cast<std::size_t>(o)];
                if (!obs.residual.evaluate(cameras[static_cast<std::size_t>(obs.camera)], points[j], r)) return false;
                cost += 0.5 * huber(r.squaredNorm(), config_.huber_px);
            }
        }
        if (initial_length_ > 0) {
            const double prior = scale_prior(path_length(cameras, w_, nullptr));
            cost += 0.5 * prior * prior;
        }
        return true;
    }

    double scale_prior(double length) const {
        return config_.window_scale_stiffness_px * (length / initial_length_ - 1.0);
    }

    /// The normal equations at the current estimate: the free cameras' dense block and gradient, each point's 3x3
    /// block and gradient, and each observation's camera-point block.
    void linearise() {
        const int n = 6 * w_.free;
        // Each free camera's block on its own, copied into the dense matrix at the end.
        std::vector<Matrix6d> camera_blocks(static_cast<std::size_t>(w_.free), Matrix6d::Zero());
        std::vector<Vector6d> camera_gradients(static_cast<std::size_t>(w_.free), Vector6d::Zero());
        points_normal_.assign(w_.points.size(), Eigen::Matrix3d::Zero());
        points_gradient_.assign(w_.points.size(), Eigen::Vector3d::Zero());
        coupling_.resize(w_.observations.size());
        Eigen::Vector2d r;
        Eigen::Matrix<double, 2, 6> d_camera;
        Eigen::Matrix<double, 2, 3> d_point;
        for (std::size_t j = 0; j < w_.points.size(); ++j) {
            const auto& point = w_.points[j];
            for (int o = point.first; o < point.first + point.count; ++o) {
                const auto& obs = w_.observations[static_cast<std::size_t>(o)];
                const int f = obs.free_camera;
                // Evaluated at the estimate evaluate_cost() accepted, where every residual is defined.
                obs.residual.evaluate(w_.T_c_w[static_cast<std::size_t>(obs.camera)], point.p_w, r, &d_camera,
                                      &d_point);
                const double weight = huber_weight(r.squaredNorm(), config_.huber_px);
                add_weighted_inner(points_normal_[j], weight, d_point, d_point);
                add_weighted_inner(points_gradient_[j], weight, d_point, r);
                if (f < 0) continue;
                add_weighted_inner(camera_blocks[static_cast<std::size_t>(f)], weight, d_camera, d_camera);
                add_weighted_inner(camera_gradients[static_cast<std::size_t>(f)], weight, d_camera, r);
                Matrix63& coupling = coupling_[static_cast<std::size_t>(o)];
                coupling.setZero();
                add_weighted_inner(coupling, weight, d_camera, d_point);
            }
        }
        cameras_normal_.setZero(n, n);
        cameras_gradient_.setZero(n);
        for (int f = 0; f < w_.free; ++f) {
            cameras_normal_.block<6, 6>(6 * f, 6 * f) = camera_blocks[static_cast<std::size_t>(f)];
            cameras_gradient_.segment<6>(6 * f) = camera_gradients[static_cast<std::size_t>(f)];
        }
        if (initial_length_ > 0 && n > 0) {
            Eigen::VectorXd d_length;
            const double prior = scale_prior(path_length(w_.T_c_w, w_, &d_length));
            const Eigen::VectorXd d_prior = (config_.window_scale_stiffness_px / initial_length_) * d_length;
            cameras_normal_.noalias() += d_prior * d_prior.transpose();
            cameras_gradient_.noalias() += prior * d_prior;
        }
        state_norm_ = 0;
        for (const Pose& T : w_.T_c_w) state_norm_ += T.translation().squaredNorm();
        for (const auto& point : w_.points) state_norm_ += point.p_w.squaredNorm();
        state_norm_ = std::sqrt(state_norm_);
    }

    /// The damped step into camera_step_ and point_step_, and the cost decrease the linear model predicts; false
    /// where the damped system could not be solved.
    bool step(double damping, double& predicted) {
        const auto damped = [damping](double diagonal) { return damping * std::clamp(diagonal, 1e-6, 1e32); };
        const int n = 6 * w_.free;
        Eigen::MatrixXd reduced = cameras_normal_;
        Eigen::VectorXd rhs = -cameras_gradient_;
        for (int i = 0; i < n; ++i) reduced(i, i) += damped(cameras_normal_(i, i));
        inverse_points_.resize(w_.points.size());
        for (std::size_t j = 0; j < w_.points.size(); ++j) {
            Eigen::Matrix3d V = points_normal_[j];
            for (int i = 0; i < 3; ++i) V(i, i) += damped(points_normal_[j](i, i));
            bool invertible = false;
            double determinant = 0;
            V.computeInverseAndDetWithCheck(inverse_points_[j], determinant, invertible);
            if (!invertible) return false;
            const auto& point = w_.points[j];
            for (int a = point.first; a < point.first + point.count; ++a) {
                const int fa = w_.observations[static_cast<std::size_t>(a)].free_camera;
                if (fa < 0) continue;
                Matrix63 Y;
                multiply(coupling_[static_cast<std::size_t>(a)], inverse_points_[j], Y);
                const Eigen::Vector3d& g = points_gradient_[j];
                for (int i = 0; i < 6; ++i) rhs(6 * fa + i) += Y(i, 0) * g(0) + Y(i, 1) * g(1) + Y(i, 2) * g(2);
                // The reduced matrix's lower triangle only, which is all its LDLT reads: each pair of the point's
                // observations once, into the block below the diagonal (transposed where the later one's camera
                // comes first).
                for (int b = a; b < point.first + point.count; ++b) {
                    const int fb = w_.observations[static_cast<std::size_t>(b)].free_camera;
                    if (fb < 0) continue;
                    Matrix6d block;
                    multiply_transposed(Y, coupling_[static_cast<std::size_t>(b)], block);
                    if (fa >= fb) {
                        for (int k = 0; k < 6; ++k)
                            for (int i = 0; i < 6; ++i) reduced(6 * fa + i, 6 * fb + k) -= block(i, k);
                    } else {
                        for (int k = 0; k < 6; ++k)
                            for (int i = 0; i < 6; ++i) reduced(6 * fb + k, 6 * fa + i) -= block(i, k);
                    }
                }
            }
        }
        camera_step_ =
            n > 0 ? Eigen::VectorXd(Eigen::LDLT<Eigen::MatrixXd, Eigen::Lower>(reduced).solve(rhs)) : Eigen::VectorXd();
        if (!camera_step_.allFinite()) return false;
        point_step_.resize(w_.points.size());
        // The linear model's decrease: (-g^T step + damping step^T D step) / 2, D the clamped diagonal.
        double model = -cameras_gradient_.dot(camera_step_);
        for (int i = 0; i < n; ++i) model += damped(cameras_normal_(i, i)) * camera_step_(i) * camera_step_(i);
        double squared_step = camera_step_.squaredNorm();
        for (std::size_t j = 0; j < w_.points.size(); ++j) {
            Eigen::Vector3d g = points_gradient_[j];
            const auto& point = w_.points[j];
            for (int a = point.first; a < point.first + point.count; ++a) {
                const int fa = w_.observations[static_cast<std::size_t>(a)].free_camera;
                if (fa < 0) continue;
                const Matrix63& coupling = coupling_[static_cast<std::size_t>(a)];
                for (int k = 0; k < 3; ++k)
                    for (int i = 0; i < 6; ++i) g(k) += coupling(i, k) * camera_step_(6 * fa + i);
            }
            point_step_[j] = -(inverse_points_[j] * g);
            if (!point_step_[j].allFinite()) return false;
            model -= points_gradient_[j].dot(point_step_[j]);
            for (int i = 0; i < 3; ++i)
                model += damped(points_normal_[j](i, i)) * point_step_[j](i) * point_step_[j](i);
            squared_step += point_step_[j].squaredNorm();
        }
        predicted = 0.5 * model;
        step_norm_ = std::sqrt(squared_step);
        return true;
    }

    Window& w_;
    const BundleAdjustmentConfig& config_;
    double initial_length_;
    Eigen::MatrixXd cameras_normal_;
    Eigen::VectorXd cameras_gradient_, camera_step_;
    std::vector<Eigen::Matrix3d> points_normal_, inverse_points_;
    std::vector<Eigen::Vector3d> points_gradient_, point_step_;
    std::vector<Matrix63> coupling_;  // per observation of a free camera: d_camera^T W d_point
    double state_norm_ = 0, step_norm_ = 0;
};

}  // namespace

Result<BundleAdjustmentReport> adjust_local_window(Map& map, const BundleAdjustmentConfig& config, double focal_px) {
    BundleAdjustmentReport report;
    const auto& keyframes = map.keyframes();
    report.keyframes = static_cast<int>(keyframes.size());
    std::unordered_map<KeyframeId, int> camera_of;
    std::vector<Pose> T_c_w;
    for (const Keyframe& k : keyframes) {
        if (!k.T_w_c.translation().allFinite() || !k.T_w_c.rotation().coeffs().allFinite())
            return make_error("local bundle adjustment: keyframe " + std::to_string(k.id) + " has a non-finite pose");
        camera_of.emplace(k.id, static_cast<int>(T_c_w.size()));
        T_c_w.push_back(k.T_w_c.inverse());
    }
    // Points with two or more observations constrain the poses; the rest wait for a second view.
    std::vector<PointId> adjusted_points;
    for (const auto& [id, point] : map.points()) {
        if (point.observations.size() < 2) continue;
        if (!point.p_w.allFinite())
            return make_error("local bundle adjustment: point " + std::to_string(id) + " has a non-finite position");
        adjusted_points.push_back(id);
    }
    if (adjusted_points.empty() || keyframes.size() < 2) return report;

    Window window;
    std::vector<int> observations_of_camera(keyframes.size(), 0);
    double initial_sq = 0;
    for (const PointId id : adjusted_points) {
        const MapPoint& point = *map.point(id);
        Window::Point solver_point{id, point.p_w, static_cast<int>(window.observations.size()), 0};
        for (const Observation& o : point.observations) {
            const int camera = camera_of.at(o.keyframe);
            const double e =
                observation_error_px(T_c_w[static_cast<std::size_t>(camera)], point.p_w, o.bearing, focal_px);
            // 90 degrees or more off (a chord of sqrt(2)): outside the residual's domain, and removed below.
            if (!(e < std::sqrt(2.0) * focal_px)) continue;
            window.observations.push_back({camera, TangentBearingResidual(o.bearing, focal_px)});
            ++solver_point.count;
            ++observations_of_camera[static_cast<std::size_t>(camera)];
            initial_sq += e * e;
        }
        report.observations += solver_point.count;
        if (solver_point.count > 0) window.points.push_back(solver_point);
    }
    if (report.observations == 0) return report;
    report.points = static_cast<int>(adjusted_points.size());
    report.initial_rms_px = std::sqrt(initial_sq / report.observations);

    // The cameras with an observation, in the map's order; the oldest fixed_keyframes of the map's window fixed.
    const int fixed = std::min(config.fixed_keyframes, static_cast<int>(keyframes.size()));
    std::vector<int> window_camera(keyframes.size(), -1);
    for (int k = 0; k < static_cast<int>(keyframes.size()); ++k) {
        if (observations_of_camera[static_cast<std::size_t>(k)] == 0) continue;
        window_camera[static_cast<std::size_t>(k)] = static_cast<int>(window.T_c_w.size());
        window.keyframes.push_back(keyframes[static_cast<std::size_t>(k)].id);
        window.T_c_w.push_back(T_c_w[static_cast<std::size_t>(k)]);
        window.free_index.push_back(k < fixed ? -1 : window.free++);
    }
    for (auto& obs : window.observations) {
        obs.camera = window_camera[static_cast<std::size_t>(obs.camera)];
        obs.free_camera = window.free_index[static_cast<std::size_t>(obs.camera)];
    }
    // The newest keyframe is on the path too: its pose was tracked against the window's points, so it carries
    // their scale (leaving it out did worse on the short drives and KITTI: docs/decisions.md).
    const double initial_length = config.hold_window_scale ? path_length(window.T_c_w, window, nullptr) : 0.0;
    WindowSolver solver(window, config, initial_length > 1e-9 ? initial_length : 0.0);
    report.iterations = solver.solve();

    // Write back, then drop what still does not fit.
    for (std::size_t c = 0; c < window.keyframes.size(); ++c) {
        T_c_w[static_cast<std::size_t>(camera_of.at(window.keyframes[c]))] = window.T_c_w[c];
        map.keyframe(window.keyframes[c])->T_w_c = window.T_c_w[c].inverse();
    }
    for (const auto& solved : window.points) map.point(solved.id)->p_w = solved.p_w;
    double final_sq = 0;
    int kept = 0;
    for (const PointId id : adjusted_points) {
        MapPoint* point = map.point(id);
        auto& obs = point->observations;
        for (auto it = obs.begin(); it != obs.end();) {
            const double e = observation_error_px(T_c_w[static_cast<std::size_t>(camera_of.at(it->keyframe))],
                                                  point->p_w, it->bearing, focal_px);
            if (e > config.outlier_px) {
                it = obs.erase(it);
                ++report.removed_observations;
            } else {
                final_sq += e * e;
                ++kept;
                ++it;
            }
        }
        if (obs.empty()) map.remove_point(id);
    }
    report.final_rms_px = kept > 0 ? std::sqrt(final_sq / kept) : 0.0;
    return report;
}

}  // namespace kuupvo::vo
