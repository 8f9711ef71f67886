#include "tools/calibrate/calibrate_cli.hpp"

#include <cmath>

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "common/config/json_visitors.hpp"
#include "common/log.hpp"
#include "tools/calibrate/image_input.hpp"

namespace kuupvo::calibrate {
namespace {

/// The undistorted sample of a fisheye shows this much of its width: a pinhole cannot show all 160 degrees.
constexpr double kFisheyeSampleFov_deg = 120;

Result<double> number_of(const std::string& flag, const std::string& text) {
    const nlohmann::json parsed = nlohmann::json::parse(text, nullptr, false);
    if (parsed.is_discarded() || !parsed.is_number()) return make_error(flag + ": '" + text + "' is not a number");
    return parsed.get<double>();
}

Result<int> whole_number_of(const std::string& flag, const std::string& text, int min, int max) {
    auto value = number_of(flag, text);
    if (!value) return value.error();
    if (*value != std::floor(*value) || *value < min || *value > max)
        return make_error(log::str(flag, ": ", text, " is not a whole number in [", min, ", ", max, "]"));
    return static_cast<int>(*value);
}

}  // namespace

std::string usage() {
    return "kuupvo-calibrate: calibrate a camera from views of a chessboard or ChArUco board\n"
           "\n"
           "usage: kuupvo-calibrate --input PATH --out DIR [options]\n"
           "\n"
           "  --input PATH         a folder of images (png, jpg, ...) or a video file\n"
           "  --out DIR            writes camera.json (the camera block for config/*.json or kuupvod --config),\n"
           "                       report.txt, coverage.png and undistorted.png\n"
           "  --board TYPE         chessboard | charuco (chessboard)\n"
           "  --squares CxR        squares across and down (12x9: a board with 11x8 inner corners)\n"
           "  --square-size M      side of a printed square [m] (0.03)\n"
           "  --marker-size M      ChArUco: side of a printed marker [m] (0.022)\n"
           "  --dictionary NAME    ChArUco: 4x4_50 ... 6x6_1000 (5x5_100)\n"
           "  --model NAME         fisheye | pinhole, or kannala_brandt | pinhole_radtan (fisheye)\n"
           "  --k3                 pinhole: also estimate k3 (for wide lenses)\n"
           "  --every N            video: use every N-th frame (10)\n"
           "  --min-views N        fewest views with the board to calibrate from (8)\n"
           "  --outlier-factor F   drop views whose RMS error is above F times the median... (3)\n"
           "  --outlier-floor PX   ...and above PX pixels, then solve again (0.5)\n"
           "  --undistort-fov DEG  horizontal field of view of undistorted.png; 0 keeps the camera's focal\n"
           "                       length (fisheye: 120, pinhole: 0)\n"
           "  --help               this text\n";
}

Result<CalibrateOptions> parse_arguments(const std::vector<std::string>& arguments) {
    CalibrateOptions options;
    nlohmann::json board = config::write(options.board);
    for (std::size_t i = 0; i < arguments.size(); ++i) {
        const std::string& flag = arguments[i];
        if (flag == "--help" || flag == "-h") {
            options.help = true;
            return options;
        }
        if (flag == "--k3") {
            options.settings.estimate_k3 = true;
            continue;
        }
        if (i + 1 >= arguments.size()) return make_error(flag + " needs a value");
        const std::string& value = arguments[++i];
        if (flag == "--input") {
            options.input = value;
        } else if (flag == "--out") {
            options.out_dir = value;
        } else if (flag == "--board") {
            board["type"] = value;
        } else if (flag == "--squares") {
            int columns = 0, rows = 0;
            char x = 0, rest = 0;
            if (std::sscanf(value.c_str(), "%d%c%d%c", &columns, &x, &rows, &rest) != 3 || (x != 'x' && x != 'X'))
                return make_error("--squares takes COLUMNSxROWS, e.g. 12x9, got '" + value + "'");
            board["columns"] = columns;
            board["rows"] = rows;
        } else if (flag == "--square-size" || flag == "--marker-size") {
            auto size = number_of(flag, value);
            if (!size) return size.error();
            board[flag == "--square-size" ? "square_m" : "marker_m"] = *size;
        } else if (flag == "--dictionary") {
            board["dictionary"] = value;
        } else if (flag == "--model") {
            const std::string name = value == "fisheye"   ? "kannala_brandt"
                                     : value == "pinhole" ? "pinhole_radtan"
                                                          : value;
            if (!value_of(name, kCameraModelNames, options.settings.model))
                return make_error("--model: '" + value +
                                  "' is not one of: fisheye, pinhole, kannala_brandt, pinhole_radtan");
        } else if (flag == "--every") {
            auto n = whole_number_of(flag, value, 1, 100000);
            if (!n) return n.error();
            options.every = *n;
        } else if (flag == "--min-views") {
            auto n = whole_number_of(flag, value, 3, 100000);
            if (!n) return n.error();
            options.settings.min_views = *n;
        } else if (flag == "--outlier-factor" || flag == "--outlier-floor" || flag == "--undistort-fov") {
            auto number = number_of(flag, value);
            if (!number) return number.error();
            if (flag == "--outlier-factor") {
                if (!(*number >= 1)) return make_error("--outlier-factor: " + value + " is below 1");
                options.settings.outlier_factor = *number;
            } else if (flag == "--outlier-floor") {
                if (!(*number >= 0)) return make_error("--outlier-floor: " + value + " is negative");
                options.settings.outlier_floor_px = *number;
            } else {
                if (!(*number >= 0 && *number <= 170))
                    return make_error("--undistort-fov: " + value + " is not in [0, 170]");
                options.undistort_fov_deg = *number;
            }
        } else {
            return make_error("unknown option '" + flag + "' (see --help)");
        }
    }
    auto spec = config::read(board, vo::BoardSpec{}, "board");
    if (!spec) return spec.error();
    options.board = *spec;
    if (options.settings.estimate_k3 && options.settings.model != CameraModelType::pinhole_radtan)
        return make_error("--k3 is for the pinhole model (--model pinhole): the fisheye model always has k1..k4");
    if (options.undistort_fov_deg < 0)
        options.undistort_fov_deg =
            options.settings.model == CameraModelType::kannala_brandt ? kFisheyeSampleFov_deg : 0;
    if (options.input.empty()) return make_error("no input: give --input FOLDER or --input VIDEO (see --help)");
    if (options.out_dir.empty()) return make_error("no output folder: give --out DIR (see --help)");
    return options;
}

Result<CalibrationRun> run_calibration(const CalibrateOptions& options) {
    auto board = vo::CalibrationBoard::create(options.board);
    if (!board) return board.error();
    CalibrationRun run;
    run.inputs.path = options.input;
    run.inputs.board = board->description();
    std::vector<BoardView> views;
    // The sample to undistort: the view where the board looks largest, whose straightened squares show best.
    cv::Mat sample;
    double sample_area = -1;
    auto input = for_each_image(options.input, options.every, [&](const InputImage& image) {
        auto corners = board->detect(image.grey);
        if (!corners) {
            run.inputs.no_board.push_back(image.name);
            return;
        }
        std::vector<cv::Point2f> hull;
        cv::convexHull(corners->image_points, hull);
        const double area = cv::contourArea(hull);
        if (area > sample_area) {
            sample_area = area;
            sample = image.grey.clone();
        }
        views.push_back({image.name, std::move(*corners)});
    });
    if (!input) return input.error();
    run.inputs.images = input->images;
    run.inputs.skipped = input->skipped;
    if (views.empty())
        return make_error(log::str("no board found in any of the ", input->images, " images of ", options.input,
                                   ": looked for ", board->description(),
                                   "; check --board, --squares (squares, not inner corners) and the lighting"));
    auto calibration = calibrate(views, input->size, options.settings);
    if (!calibration) return calibration.error();
    run.calibration = std::move(calibration).value();
    std::vector<BoardView> used;
    for (const BoardView& view : views)
        for (const ViewError& e : run.calibration.used)
            if (e.name == view.name) used.push_back(view);
    run.coverage = board_coverage(used, input->size);
    if (auto ok = write_outputs(options.out_dir, run.calibration, run.coverage, used, run.inputs, sample,
                                options.undistort_fov_deg);
        !ok)
        return ok.error();
    return run;
}

}  // namespace kuupvo::calibrate
