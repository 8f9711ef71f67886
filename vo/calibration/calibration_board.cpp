#include "vo/calibration/calibration_board.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/calib3d.hpp>
#include <opencv2/core/version.hpp>
#include <opencv2/imgproc.hpp>

#include "common/config/json_visitors.hpp"
#include "common/log.hpp"

// OpenCV 4.7 moved ArUco into objdetect, with value-type boards and a CharucoDetector; before it, the contrib
// aruco module had Ptr-held boards and free functions.
#if CV_VERSION_MAJOR > 4 || (CV_VERSION_MAJOR == 4 && CV_VERSION_MINOR >= 7)
#define KUUPVO_ARUCO_IN_OBJDETECT 1
#include <opencv2/objdetect/charuco_detector.hpp>
#else
#define KUUPVO_ARUCO_IN_OBJDETECT 0
#include <opencv2/aruco.hpp>
#include <opencv2/aruco/charuco.hpp>
#endif

namespace kuupvo::vo {

namespace {

/// Fewest ChArUco corners a view must show to be used: a pose from a plane needs four, and a few more keep a
/// partial view from pulling the calibration around.
constexpr std::size_t kMinCharucoCorners = 6;

/// Chessboard corners refined to sub-pixel, with a search window that stays inside the squares around each corner
/// however large or small the board appears.
void refine_corners(const cv::Mat& grey, std::vector<cv::Point2f>& corners, int inner_columns) {
    double spacing = 1e9;
    for (std::size_t k = 0; k + 1 < corners.size(); ++k) {
        if (static_cast<int>(k + 1) % inner_columns == 0) continue;  // end of a row
        spacing = std::min(spacing, static_cast<double>(cv::norm(corners[k + 1] - corners[k])));
    }
    const int half_window = std::clamp(static_cast<int>(0.4 * spacing), 2, 11);
    cv::cornerSubPix(grey, corners, cv::Size(half_window, half_window), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-3));
}

/// True when the board points are not all on (or near) one line: a pose needs a spread in both directions.
bool spread_in_two_directions(const std::vector<cv::Point3f>& points, double square_m) {
    double mx = 0, my = 0;
    for (const auto& p : points) {
        mx += p.x;
        my += p.y;
    }
    const double n = static_cast<double>(points.size());
    mx /= n;
    my /= n;
    double sxx = 0, syy = 0, sxy = 0;
    for (const auto& p : points) {
        sxx += (p.x - mx) * (p.x - mx);
        syy += (p.y - my) * (p.y - my);
        sxy += (p.x - mx) * (p.y - my);
    }
    sxx /= n;
    syy /= n;
    sxy /= n;
    const double smallest_variance = 0.5 * (sxx + syy) - std::sqrt(0.25 * (sxx - syy) * (sxx - syy) + sxy * sxy);
    return smallest_variance >= 0.09 * square_m * square_m;  // a spread of at least 0.3 squares
}

/// ChArUco corners refined again, each with a window that stays clear of the markers around it. OpenCV's own
/// refinement shifts its result by half a pixel (from 4.5.4 until a 2026 fix: opencv PR 28380), so the corners
/// are re-refined here from where it left them, which cornerSubPix converges from whatever the start.
void refine_charuco_corners(const cv::Mat& grey, std::vector<cv::Point2f>& corners,
                            const std::vector<std::vector<cv::Point2f>>& marker_corners) {
    const cv::TermCriteria criteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-3);
    for (cv::Point2f& corner : corners) {
        double nearest_marker = 1e9;
        for (const auto& marker : marker_corners)
            for (const cv::Point2f& m : marker)
                nearest_marker = std::min(nearest_marker, static_cast<double>(cv::norm(m - corner)));
        // A square window of half-size w reaches w * sqrt(2) from its centre: keep that short of the nearest marker.
        const int half_window = static_cast<int>(0.65 * nearest_marker);
        if (half_window < 2) continue;
        std::vector<cv::Point2f> refined{corner};
        cv::cornerSubPix(grey, refined, cv::Size(std::min(half_window, 11), std::min(half_window, 11)),
                         cv::Size(-1, -1), criteria);
        if (cv::norm(refined[0] - corner) < 0.5 * half_window) corner = refined[0];
    }
}

}  // namespace

int dictionary_size(ArucoDictionary dictionary) {
    constexpr int kSizes[4] = {50, 100, 250, 1000};
    return kSizes[static_cast<int>(dictionary) % 4];
}

struct CalibrationBoard::Charuco {
#if KUUPVO_ARUCO_IN_OBJDETECT
    explicit Charuco(const BoardSpec& spec)
        : board(cv::Size(spec.columns, spec.rows), static_cast<float>(spec.square_m), static_cast<float>(spec.marker_m),
                cv::aruco::getPredefinedDictionary(static_cast<int>(spec.dictionary))),
          detector(board),
          corner_positions(board.getChessboardCorners()) {}
    cv::aruco::CharucoBoard board;
    cv::aruco::CharucoDetector detector;
#else
    explicit Charuco(const BoardSpec& spec)
        : dictionary(cv::aruco::getPredefinedDictionary(static_cast<int>(spec.dictionary))),
          board(cv::aruco::CharucoBoard::create(spec.columns, spec.rows, static_cast<float>(spec.square_m),
                                                static_cast<float>(spec.marker_m), dictionary)),
          parameters(cv::aruco::DetectorParameters::create()),
          corner_positions(board->chessboardCorners) {}
    cv::Ptr<cv::aruco::Dictionary> dictionary;
    cv::Ptr<cv::aruco::CharucoBoard> board;
    cv::Ptr<cv::aruco::DetectorParameters> parameters;
#endif
    std::vector<cv::Point3f> corner_positions;  ///< board position [m] of each ChArUco corner id
};

Result<CalibrationBoard> CalibrationBoard::create(const BoardSpec& spec) {
    // The same checks as a params file gets, so a bad flag reads like a bad key.
    auto checked = config::read(config::write(spec), BoardSpec{}, "board");
    if (!checked) return checked.error();
    std::shared_ptr<const Charuco> charuco;
    if (spec.type == BoardPattern::charuco) charuco = std::make_shared<const Charuco>(spec);
    return CalibrationBoard(spec, std::move(charuco));
}

std::string CalibrationBoard::description() const {
    if (spec_.type == BoardPattern::chessboard)
        return log::str("a chessboard of ", spec_.columns, "x", spec_.rows, " squares (", spec_.inner_columns(), "x",
                        spec_.inner_rows(), " inner corners)");
    return log::str("a ChArUco board of ", spec_.columns, "x", spec_.rows, " squares with ",
                    name_of(spec_.dictionary, kArucoDictionaryNames), " markers");
}

std::optional<BoardCorners> CalibrationBoard::detect(const cv::Mat& grey) const {
    return spec_.type == BoardPattern::chessboard ? detect_chessboard(grey) : detect_charuco(grey);
}

std::optional<BoardCorners> CalibrationBoard::detect_chessboard(const cv::Mat& grey) const {
    BoardCorners found;
    const cv::Size pattern(spec_.inner_columns(), spec_.inner_rows());
    // FAST_CHECK turns images without a board away quickly, which matters for long videos.
    const int flags = cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_FAST_CHECK;
    if (!cv::findChessboardCorners(grey, pattern, found.image_points, flags)) return std::nullopt;
    refine_corners(grey, found.image_points, spec_.inner_columns());
    const auto square = static_cast<float>(spec_.square_m);
    for (int j = 0; j < spec_.inner_rows(); ++j)
        for (int i = 0; i < spec_.inner_columns(); ++i)
            found.board_points.emplace_back(static_cast<float>(i + 1) * square, static_cast<float>(j + 1) * square,
                                            0.0f);
    return found;
}

std::optional<BoardCorners> CalibrationBoard::detect_charuco(const cv::Mat& grey) const {
    std::vector<cv::Point2f> corners;
    std::vector<int> ids;
    std::vector<std::vector<cv::Point2f>> marker_corners;
    std::vector<int> marker_ids;
#if KUUPVO_ARUCO_IN_OBJDETECT
    charuco_->detector.detectBoard(grey, corners, ids, marker_corners, marker_ids);
#else
    cv::aruco::detectMarkers(grey, charuco_->dictionary, marker_corners, marker_ids, charuco_->parameters);
    if (marker_ids.empty()) return std::nullopt;
    cv::aruco::interpolateCornersCharuco(marker_corners, marker_ids, grey, charuco_->board, corners, ids);
#endif
    if (corners.size() < kMinCharucoCorners || corners.size() != ids.size()) return std::nullopt;
    refine_charuco_corners(grey, corners, marker_corners);
    BoardCorners found;
    for (std::size_t k = 0; k < ids.size(); ++k) {
        if (ids[k] < 0 || static_cast<std::size_t>(ids[k]) >= charuco_->corner_positions.size()) continue;
        found.image_points.push_back(corners[k]);
        found.board_points.push_back(charuco_->corner_positions[static_cast<std::size_t>(ids[k])]);
    }
    if (found.image_points.size() < kMinCharucoCorners || !spread_in_two_directions(found.board_points, spec_.square_m))
        return std::nullopt;
    return found;
}

BoardImage CalibrationBoard::image(int pixels_per_square) const {
    const int margin = pixels_per_square;
    const cv::Size size((spec_.columns + 2) * pixels_per_square, (spec_.rows + 2) * pixels_per_square);
    BoardImage out;
    out.metres_per_texel = spec_.square_m / pixels_per_square;
    if (spec_.type == BoardPattern::charuco) {
#if KUUPVO_ARUCO_IN_OBJDETECT
        charuco_->board.generateImage(size, out.texels, margin, 1);
#else
        charuco_->board->draw(size, out.texels, margin, 1);
#endif
        return out;
    }
    out.texels = cv::Mat(size, CV_8UC1, cv::Scalar(255));
    for (int y = 0; y < spec_.rows; ++y)
        for (int x = 0; x < spec_.columns; ++x)
            if ((x + y) % 2 == 0)
                out.texels(cv::Rect(margin + x * pixels_per_square, margin + y * pixels_per_square, pixels_per_square,
                                    pixels_per_square))
                    .setTo(0);
    return out;
}

}  // namespace kuupvo::vo
