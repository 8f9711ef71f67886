#include "tools/calibrate/calibration.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include <Eigen/Dense>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include "common/log.hpp"

namespace kuupvo::calibrate {
namespace {

/// Rounds of outlier dropping before the calibration is taken as it is.
constexpr int kMaxOutlierRounds = 10;
/// Bearings further off axis than this (cos of 80 degrees) are left out of the pinhole start of the pose fit:
/// their normalised coordinates run off towards infinity. The pixel-space refinement uses every corner.
constexpr double kMinForwardComponent = 0.17;

/// cv::fisheye::calibrate starts each view's pose from a homography of its corners' undistorted (pinhole)
/// coordinates, which run off to infinity towards 90 degrees off axis. It starts from f = width / pi, which puts
/// the edge of a 160 degree image at 90 degrees; so a first solve uses only views within this share of the image
/// width from the centre, and its lens tells which corners of the others are too far off axis to start from.
constexpr double kCentralRadiusOfWidth = 0.4;
/// Corners further off axis than this (under the first solve's lens) are left out of the fisheye solve.
constexpr double kMaxFisheyeAngle_deg = 85;
constexpr std::size_t kMinCornersPerView = 6;

struct Solved {
    CameraCalibration camera;
    std::vector<cv::Vec3d> rvecs, tvecs;  ///< T_c_b of each view, as OpenCV gives it
};

/// Sum of squared pixel errors of a view seen from pose (R, t) (board to camera), and the residuals when asked;
/// nullopt when a corner does not project (outside the model's field of view).
std::optional<double> squared_error(const vo::CameraModel& camera, const Eigen::Matrix3d& R, const Eigen::Vector3d& t,
                                    const vo::BoardCorners& view, Eigen::VectorXd* residuals = nullptr) {
    double sum = 0;
    if (residuals) residuals->resize(2 * static_cast<Eigen::Index>(view.board_points.size()));
    for (std::size_t k = 0; k < view.board_points.size(); ++k) {
        const cv::Point3f& b = view.board_points[k];
        const auto uv = camera.project(R * Eigen::Vector3d(b.x, b.y, b.z) + t);
        if (!uv) return std::nullopt;
        const Eigen::Vector2d e = *uv - Eigen::Vector2d(view.image_points[k].x, view.image_points[k].y);
        if (residuals) residuals->segment<2>(2 * static_cast<Eigen::Index>(k)) = e;
        sum += e.squaredNorm();
    }
    return sum;
}

/// One run of OpenCV's solver; `guess`, when given, is where a fisheye solve starts.
Result<Solved> solve(const std::vector<const BoardView*>& views, cv::Size size, const CalibrationSettings& settings,
                     const std::optional<CameraCalibration>& guess = std::nullopt) {
    std::vector<std::vector<cv::Point3f>> board_points;
    std::vector<std::vector<cv::Point2f>> image_points;
    for (const BoardView* view : views) {
        board_points.push_back(view->corners.board_points);
        image_points.push_back(view->corners.image_points);
    }
    Solved out;
    CameraCalibration& c = out.camera;
    c.model = settings.model;
    c.width = size.width;
    c.height = size.height;
    c.calibrated = true;
    const cv::TermCriteria criteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 200, 1e-12);
    try {
        if (settings.model == CameraModelType::kannala_brandt) {
            cv::Matx33d K;
            cv::Vec4d D;
            int flags = cv::fisheye::CALIB_RECOMPUTE_EXTRINSIC | cv::fisheye::CALIB_FIX_SKEW;
            if (guess) {
                K = cv::Matx33d(guess->fx, 0, guess->cx, 0, guess->fy, guess->cy, 0, 0, 1);
                for (int k = 0; k < 4; ++k) D[k] = guess->distortion[static_cast<std::size_t>(k)];
                flags |= cv::fisheye::CALIB_USE_INTRINSIC_GUESS;
            }
            cv::fisheye::calibrate(board_points, image_points, size, K, D, out.rvecs, out.tvecs, flags, criteria);
            c.fx = K(0, 0);
            c.fy = K(1, 1);
            c.cx = K(0, 2);
            c.cy = K(1, 2);
            c.distortion = {D[0], D[1], D[2], D[3]};
        } else {
            cv::Mat K = cv::Mat::eye(3, 3, CV_64F), D = cv::Mat::zeros(5, 1, CV_64F);
            cv::calibrateCamera(board_points, image_points, size, K, D, out.rvecs, out.tvecs,
                                settings.estimate_k3 ? 0 : cv::CALIB_FIX_K3, criteria);
            c.fx = K.at<double>(0, 0);
            c.fy = K.at<double>(1, 1);
            c.cx = K.at<double>(0, 2);
            c.cy = K.at<double>(1, 2);
            c.distortion = {D.at<double>(0), D.at<double>(1), D.at<double>(2), D.at<double>(3)};
            if (settings.estimate_k3) c.distortion.push_back(D.at<double>(4));
        }
    } catch (const cv::Exception& e) {
        return make_error(log::str("the ", name_of(settings.model, kCameraModelNames), " solver failed on ",
                                   views.size(), " views: ", e.what()));
    }
    return out;
}

double median_of(std::vector<double> values) {
    std::sort(values.begin(), values.end());
    const std::size_t n = values.size();
    return n % 2 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

/// The pose of the board in a view with the camera fixed, minimising the pixel error by Levenberg-Marquardt from
/// a planar PnP start on the undistorted bearings. nullopt when too few corners unproject to start from.
std::optional<std::pair<Eigen::Matrix3d, Eigen::Vector3d>> fit_board_pose(const vo::CameraModel& camera,
                                                                          const vo::BoardCorners& view) {
    std::vector<cv::Point3f> start_board;
    std::vector<cv::Point2f> start_normalised;
    for (std::size_t k = 0; k < view.image_points.size(); ++k) {
        const auto ray = camera.unproject(Eigen::Vector2d(view.image_points[k].x, view.image_points[k].y));
        if (!ray || ray->z() < kMinForwardComponent) continue;
        start_board.push_back(view.board_points[k]);
        start_normalised.emplace_back(static_cast<float>(ray->x() / ray->z()), static_cast<float>(ray->y() / ray->z()));
    }
    if (start_board.size() < 4) return std::nullopt;
    cv::Vec3d rvec, tvec;
    if (!cv::solvePnP(start_board, start_normalised, cv::Matx33d::eye(), cv::noArray(), rvec, tvec, false,
                      cv::SOLVEPNP_IPPE))
        return std::nullopt;
    cv::Matx33d rotation;
    cv::Rodrigues(rvec, rotation);
    Eigen::Matrix3d R;
    cv::cv2eigen(rotation, R);
    Eigen::Vector3d t(tvec[0], tvec[1], tvec[2]);

    const auto perturbed = [](const Eigen::Matrix3d& R0, const Eigen::Vector3d& t0,
                              const Eigen::Matrix<double, 6, 1>& d) {
        const double angle = d.head<3>().norm();
        const Eigen::Matrix3d dR =
            angle > 0 ? Eigen::AngleAxisd(angle, d.head<3>() / angle).toRotationMatrix() : Eigen::Matrix3d::Identity();
        return std::make_pair(Eigen::Matrix3d(dR * R0), Eigen::Vector3d(t0 + d.tail<3>()));
    };
    Eigen::VectorXd residuals, plus, minus;
    auto cost = squared_error(camera, R, t, view, &residuals);
    if (!cost) return std::make_pair(R, t);
    double damping = 1e-3;
    const Eigen::Index n = residuals.size();
    for (int iteration = 0; iteration < 50; ++iteration) {
        Eigen::MatrixXd J(n, 6);
        const double step_t = 1e-6 * std::max(1.0, t.norm());
        bool differentiable = true;
        for (int p = 0; p < 6 && differentiable; ++p) {
            Eigen::Matrix<double, 6, 1> d = Eigen::Matrix<double, 6, 1>::Zero();
            d[p] = p < 3 ? 1e-6 : step_t;
            const auto [Rp, tp] = perturbed(R, t, d);
            const auto [Rm, tm] = perturbed(R, t, -d);
            differentiable = squared_error(camera, Rp, tp, view, &plus) && squared_error(camera, Rm, tm, view, &minus);
            if (differentiable) J.col(p) = (plus - minus) / (2 * d[p]);
        }
        if (!differentiable) break;
        const Eigen::Matrix<double, 6, 6> H = J.transpose() * J;
        const Eigen::Matrix<double, 6, 1> g = J.transpose() * residuals;
        bool improved = false;
        while (damping < 1e10 && !improved) {
            Eigen::Matrix<double, 6, 6> A = H;
            A.diagonal() *= 1.0 + damping;
            const Eigen::Matrix<double, 6, 1> step = -A.ldlt().solve(g);
            const auto [Rn, tn] = perturbed(R, t, step);
            Eigen::VectorXd r;
            const auto next = squared_error(camera, Rn, tn, view, &r);
            if (next && *next < *cost) {
                const bool converged = *cost - *next < 1e-12 * (1.0 + *cost);
                R = Rn;
                t = tn;
                residuals = r;
                cost = next;
                damping = std::max(1e-9, damping / 10);
                improved = true;
                if (converged) return std::make_pair(R, t);
            } else {
                damping *= 10;
            }
        }
        if (!improved) break;
    }
    return std::make_pair(R, t);
}

/// The fisheye solve's start: a first solve on the views near the centre, and the views with the corners too far
/// off axis for its pose start left out (views left with too few corners are dropped and named in `dropped`).
/// No start (and every view as it is) when fewer than three views lie near the centre.
Result<std::optional<CameraCalibration>> fisheye_start(std::vector<BoardView>& views, cv::Size size,
                                                       const CalibrationSettings& settings,
                                                       std::vector<ViewError>& dropped) {
    const cv::Point2f centre(0.5f * (size.width - 1), 0.5f * (size.height - 1));
    std::vector<const BoardView*> central;
    for (const BoardView& view : views) {
        const bool near_centre =
            std::all_of(view.corners.image_points.begin(), view.corners.image_points.end(), [&](const cv::Point2f& p) {
                return cv::norm(p - centre) < kCentralRadiusOfWidth * size.width;
            });
        if (near_centre) central.push_back(&view);
    }
    if (central.size() < 3) return std::optional<CameraCalibration>();
    auto first = solve(central, size, settings);
    if (!first) return first.error();
    auto lens = vo::CameraModel::create(first->camera);
    if (!lens) return std::optional<CameraCalibration>(first->camera);
    const double min_forward = std::cos(kMaxFisheyeAngle_deg * 3.14159265358979323846 / 180.0);
    std::vector<BoardView> kept;
    for (BoardView& view : views) {
        BoardView near_axis{view.name, {}};
        for (std::size_t k = 0; k < view.corners.image_points.size(); ++k) {
            const cv::Point2f& p = view.corners.image_points[k];
            const auto ray = lens->unproject(Eigen::Vector2d(p.x, p.y));
            if (!ray || ray->z() < min_forward) continue;
            near_axis.corners.image_points.push_back(p);
            near_axis.corners.board_points.push_back(view.corners.board_points[k]);
        }
        if (near_axis.corners.image_points.size() < kMinCornersPerView) {
            dropped.push_back({view.name, std::numeric_limits<double>::infinity(),
                               static_cast<int>(view.corners.image_points.size())});
            continue;
        }
        kept.push_back(std::move(near_axis));
    }
    views = std::move(kept);
    return std::optional<CameraCalibration>(first->camera);
}

}  // namespace

Result<Calibration> calibrate(const std::vector<BoardView>& views, cv::Size image_size,
                              const CalibrationSettings& settings) {
    const auto needed = static_cast<std::size_t>(settings.min_views);
    if (views.size() < needed)
        return make_error(log::str("too few usable views: the board was found in ", views.size(), " image",
                                   views.size() == 1 ? "" : "s", ", and a calibration needs at least ",
                                   settings.min_views, " (--min-views); take more views"));
    Calibration result;
    std::vector<BoardView> solvable = views;
    std::optional<CameraCalibration> guess;
    if (settings.model == CameraModelType::kannala_brandt) {
        auto start = fisheye_start(solvable, image_size, settings, result.dropped);
        if (!start) return start.error();
        guess = *start;
    }
    std::vector<const BoardView*> active;
    for (const BoardView& view : solvable) active.push_back(&view);
    for (int round = 0;; ++round) {
        if (active.size() < needed)
            return make_error(log::str("too few usable views: ", active.size(), " remain after dropping ",
                                       result.dropped.size(), " (outliers, or too few corners within ",
                                       kMaxFisheyeAngle_deg,
                                       " degrees of the axis) and a calibration needs at "
                                       "least ",
                                       settings.min_views,
                                       " (--min-views); the views may be blurred, "
                                       "or the lens model wrong"));
        auto solved = solve(active, image_size, settings, guess);
        if (!solved) return solved.error();
        auto model = vo::CameraModel::create(solved->camera);
        if (!model)
            return make_error("the calibrated lens is not valid over the whole image (" + model.message() +
                              "); take views that cover more of the image, the rim included");
        std::vector<double> errors;
        double sum = 0;
        std::size_t corners = 0;
        for (std::size_t k = 0; k < active.size(); ++k) {
            cv::Matx33d rotation;
            cv::Rodrigues(solved->rvecs[k], rotation);
            Eigen::Matrix3d R;
            cv::cv2eigen(rotation, R);
            const Eigen::Vector3d t(solved->tvecs[k][0], solved->tvecs[k][1], solved->tvecs[k][2]);
            const auto error = squared_error(*model, R, t, active[k]->corners);
            const std::size_t n = active[k]->corners.image_points.size();
            errors.push_back(error ? std::sqrt(*error / static_cast<double>(n))
                                   : std::numeric_limits<double>::infinity());
            if (error) sum += *error;
            corners += n;
        }
        const double threshold = std::max(settings.outlier_factor * median_of(errors), settings.outlier_floor_px);
        std::vector<const BoardView*> kept;
        std::vector<ViewError> outliers;
        for (std::size_t k = 0; k < active.size(); ++k) {
            const ViewError e{active[k]->name, errors[k], static_cast<int>(active[k]->corners.image_points.size())};
            if (errors[k] > threshold) {
                outliers.push_back(e);
            } else {
                kept.push_back(active[k]);
            }
        }
        if (outliers.empty() || round == kMaxOutlierRounds) {
            result.camera = solved->camera;
            result.rms_px = std::sqrt(sum / static_cast<double>(corners));
            for (std::size_t k = 0; k < active.size(); ++k)
                result.used.push_back(
                    {active[k]->name, errors[k], static_cast<int>(active[k]->corners.image_points.size())});
            return result;
        }
        result.dropped.insert(result.dropped.end(), outliers.begin(), outliers.end());
        active = std::move(kept);
    }
}

Result<HeldOutCheck> held_out_errors(const vo::CameraModel& camera, const std::vector<vo::BoardCorners>& views) {
    HeldOutCheck check;
    double sum = 0;
    std::size_t corners = 0;
    for (std::size_t k = 0; k < views.size(); ++k) {
        const auto pose = fit_board_pose(camera, views[k]);
        if (!pose) return make_error(log::str("held-out view ", k, ": too few corners to fit the board's pose"));
        const auto error = squared_error(camera, pose->first, pose->second, views[k]);
        if (!error) return make_error(log::str("held-out view ", k, ": a corner falls outside the lens model"));
        const std::size_t n = views[k].image_points.size();
        check.view_rms_px.push_back(std::sqrt(*error / static_cast<double>(n)));
        sum += *error;
        corners += n;
    }
    check.rms_px = corners ? std::sqrt(sum / static_cast<double>(corners)) : 0;
    return check;
}

}  // namespace kuupvo::calibrate
