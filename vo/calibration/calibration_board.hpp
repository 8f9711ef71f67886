#pragma once
// A camera calibration target: a chessboard, or a ChArUco board (a chessboard whose white squares hold ArUco
// markers, so that each corner is identified and a view showing only part of the board still counts, as near the
// rim of a fisheye). One description serves the renderer that draws it (kuupvo-synth --scene board) and the
// detector that finds its corners (kuupvo-calibrate). The ArUco calls differ between OpenCV 4.5/4.6 (contrib
// aruco) and 4.7+ (objdetect); that difference stays inside calibration_board.cpp.
#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>
#include <opencv2/core/types.hpp>

#include "common/config/schema.hpp"
#include "common/result.hpp"

namespace kuupvo::vo {

enum class BoardPattern { chessboard, charuco };

inline constexpr std::array<config::Name<BoardPattern>, 2> kBoardPatternNames{{
    {"chessboard", BoardPattern::chessboard},
    {"charuco", BoardPattern::charuco},
}};

/// OpenCV's predefined ArUco dictionaries: the values are OpenCV's own (cv::aruco::DICT_*), the same in every
/// version. Markers of NxN bits; the number is how many markers the dictionary holds.
enum class ArucoDictionary {
    d4x4_50 = 0,
    d4x4_100,
    d4x4_250,
    d4x4_1000,
    d5x5_50,
    d5x5_100,
    d5x5_250,
    d5x5_1000,
    d6x6_50,
    d6x6_100,
    d6x6_250,
    d6x6_1000,
};

inline constexpr std::array<config::Name<ArucoDictionary>, 12> kArucoDictionaryNames{{
    {"4x4_50", ArucoDictionary::d4x4_50},
    {"4x4_100", ArucoDictionary::d4x4_100},
    {"4x4_250", ArucoDictionary::d4x4_250},
    {"4x4_1000", ArucoDictionary::d4x4_1000},
    {"5x5_50", ArucoDictionary::d5x5_50},
    {"5x5_100", ArucoDictionary::d5x5_100},
    {"5x5_250", ArucoDictionary::d5x5_250},
    {"5x5_1000", ArucoDictionary::d5x5_1000},
    {"6x6_50", ArucoDictionary::d6x6_50},
    {"6x6_100", ArucoDictionary::d6x6_100},
    {"6x6_250", ArucoDictionary::d6x6_250},
    {"6x6_1000", ArucoDictionary::d6x6_1000},
}};

/// Markers a dictionary holds.
int dictionary_size(ArucoDictionary dictionary);

struct BoardSpec {
    BoardPattern type = BoardPattern::chessboard;
    int columns = 12;         ///< squares across [3, 64]; a 12x9 board has 11x8 inner corners
    int rows = 9;             ///< squares down [3, 64]
    double square_m = 0.03;   ///< side of one square as printed [m], (0, 10]
    double marker_m = 0.022;  ///< ChArUco: side of a marker as printed [m], less than square_m
    ArucoDictionary dictionary = ArucoDictionary::d5x5_100;  ///< ChArUco: the markers' dictionary

    int inner_columns() const { return columns - 1; }
    int inner_rows() const { return rows - 1; }
    /// ChArUco: markers on the board, one per white square.
    int markers() const { return columns * rows / 2; }
};

template <class V>
void describe(V& v, BoardSpec& c) {
    v.choice("type", c.type, kBoardPatternNames);
    v.field("columns", c.columns, config::Range<int>{3, 64});
    v.field("rows", c.rows, config::Range<int>{3, 64});
    v.field("square_m", c.square_m, config::Range<double>{1e-4, 10});
    v.field("marker_m", c.marker_m, config::Range<double>{1e-4, 10});
    v.choice("dictionary", c.dictionary, kArucoDictionaryNames);
    if (c.type == BoardPattern::charuco) {
        v.check(c.marker_m < c.square_m, "marker_m", "must be smaller than square_m");
        v.check(c.markers() <= dictionary_size(c.dictionary), "dictionary",
                "holds fewer markers than the board's white squares; choose a larger dictionary");
    }
}

/// The corners found in one image: each image point [px] with its position on the board [m] (board frame, z = 0).
struct BoardCorners {
    std::vector<cv::Point2f> image_points;
    std::vector<cv::Point3f> board_points;
};

/// The printable pattern as an 8-bit grey image, with a white margin of one square all round (the chessboard
/// detector needs a light border). Texel (0, 0)'s outer corner is the pattern's origin; each texel is
/// metres_per_texel wide.
struct BoardImage {
    cv::Mat texels;
    double metres_per_texel = 0;
};

class CalibrationBoard {
public:
    /// Checks the description (as the config reader does) and builds the ArUco board for ChArUco.
    static Result<CalibrationBoard> create(const BoardSpec& spec);

    /// The board's corners in a grey (CV_8UC1) image, refined to sub-pixel; nullopt when the board is not there.
    /// A chessboard counts only when every inner corner is found; a ChArUco board when at least 6 corners spanning
    /// two rows and two columns are.
    std::optional<BoardCorners> detect(const cv::Mat& grey) const;

    /// The pattern at `pixels_per_square` texels per square.
    BoardImage image(int pixels_per_square) const;

    const BoardSpec& spec() const { return spec_; }
    /// Words for messages: "a chessboard of 12x9 squares (11x8 inner corners)".
    std::string description() const;

    struct Charuco;  ///< the OpenCV-version-specific ArUco objects

private:
    explicit CalibrationBoard(const BoardSpec& spec, std::shared_ptr<const Charuco> charuco)
        : spec_(spec), charuco_(std::move(charuco)) {}
    std::optional<BoardCorners> detect_chessboard(const cv::Mat& grey) const;
    std::optional<BoardCorners> detect_charuco(const cv::Mat& grey) const;

    BoardSpec spec_;
    std::shared_ptr<const Charuco> charuco_;  ///< null for a chessboard
};

}  // namespace kuupvo::vo
