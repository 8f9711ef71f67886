#include "tools/calibrate/report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "common/config/json_visitors.hpp"
#include "common/log.hpp"
#include "common/text_file.hpp"
#include "vo/camera/undistorter.hpp"

namespace kuupvo::calibrate {
namespace {

/// The rim starts two thirds of the way from the image centre to each edge.
constexpr double kRimStart = 2.0 / 3.0;
/// Below these shares of the image and of its rim the report advises more views.
constexpr double kThinImageCoverage = 0.6, kThinRimCoverage = 0.4;

bool in_rim(int u, int v, cv::Size size) {
    const double du = std::abs(u - 0.5 * (size.width - 1)) / (0.5 * size.width);
    const double dv = std::abs(v - 0.5 * (size.height - 1)) / (0.5 * size.height);
    return std::max(du, dv) > kRimStart;
}

std::string fixed(double value, int decimals) {
    char text[64];
    std::snprintf(text, sizeof text, "%.*f", decimals, value);
    return text;
}

}  // namespace

Coverage board_coverage(const std::vector<BoardView>& views, cv::Size image_size) {
    Coverage coverage;
    coverage.views_per_pixel = cv::Mat::zeros(image_size, CV_16UC1);
    cv::Mat outline(image_size, CV_8UC1);
    for (const BoardView& view : views) {
        std::vector<cv::Point> hull;
        std::vector<cv::Point> points;
        for (const cv::Point2f& p : view.corners.image_points) points.emplace_back(cvRound(p.x), cvRound(p.y));
        cv::convexHull(points, hull);
        outline.setTo(0);
        cv::fillConvexPoly(outline, hull, cv::Scalar(1));
        cv::add(coverage.views_per_pixel, outline, coverage.views_per_pixel, cv::noArray(), CV_16UC1);
    }
    long covered = 0, rim = 0, rim_covered = 0;
    for (int v = 0; v < image_size.height; ++v) {
        const auto* row = coverage.views_per_pixel.ptr<std::uint16_t>(v);
        for (int u = 0; u < image_size.width; ++u) {
            const bool seen = row[u] > 0;
            covered += seen;
            if (in_rim(u, v, image_size)) {
                ++rim;
                rim_covered += seen;
            }
        }
    }
    coverage.image_fraction = static_cast<double>(covered) / image_size.area();
    coverage.rim_fraction = rim ? static_cast<double>(rim_covered) / static_cast<double>(rim) : 0;
    return coverage;
}

cv::Mat coverage_heat_map(const Coverage& coverage, const std::vector<BoardView>& views) {
    double most = 0;
    cv::minMaxLoc(coverage.views_per_pixel, nullptr, &most);
    cv::Mat scaled, heat;
    coverage.views_per_pixel.convertTo(scaled, CV_8UC1, most > 0 ? 255.0 / most : 0.0);
    cv::applyColorMap(scaled, heat, cv::COLORMAP_JET);
    for (const BoardView& view : views)
        for (const cv::Point2f& p : view.corners.image_points)
            cv::circle(heat, cv::Point(cvRound(p.x), cvRound(p.y)), 1, cv::Scalar(255, 255, 255), cv::FILLED);
    const cv::Size size = heat.size();
    const int rim_u = static_cast<int>(std::lround(0.5 * size.width * (1 - kRimStart)));
    const int rim_v = static_cast<int>(std::lround(0.5 * size.height * (1 - kRimStart)));
    cv::rectangle(heat, cv::Rect(rim_u, rim_v, size.width - 2 * rim_u, size.height - 2 * rim_v),
                  cv::Scalar(255, 255, 255), 1);
    const std::string caption =
        log::str("views per pixel, most ", static_cast<int>(most), "; image ", fixed(100 * coverage.image_fraction, 0),
                 " %, rim (outside the box) ", fixed(100 * coverage.rim_fraction, 0), " % covered");
    cv::putText(heat, caption, cv::Point(8, size.height - 10), cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(255, 255, 255),
                1, cv::LINE_AA);
    return heat;
}

std::string camera_block(const CameraCalibration& camera) {
    nlohmann::ordered_json document;
    document["camera"] = config::write(camera);
    return document.dump(2) + "\n";
}

std::string report_text(const Calibration& calibration, const Coverage& coverage, const CalibrationInputs& inputs) {
    const CameraCalibration& c = calibration.camera;
    std::string text = "kuupvo-calibrate report\n\n";
    text += log::str("input: ", inputs.path, ", ", inputs.images, " images; board: ", inputs.board, "\n");
    text += log::str("model: ", name_of(c.model, kCameraModelNames), ", ", c.width, "x", c.height, "\n");
    text += "fx " + fixed(c.fx, 3) + "  fy " + fixed(c.fy, 3) + "  cx " + fixed(c.cx, 3) + "  cy " + fixed(c.cy, 3) +
            " [px]\ndistortion";
    for (double k : c.distortion) text += " " + fixed(k, 6);
    text += log::str("\n\nRMS reprojection error: ", fixed(calibration.rms_px, 3), " px over ", calibration.used.size(),
                     " views\n");
    text += log::str("coverage: ", fixed(100 * coverage.image_fraction, 1), " % of the image, ",
                     fixed(100 * coverage.rim_fraction, 1), " % of its rim (the outer third towards each edge)\n");
    if (coverage.image_fraction < kThinImageCoverage || coverage.rim_fraction < kThinRimCoverage)
        text +=
            "advice: the board covered too little of the image; add views with the board near the edges and "
            "corners (see coverage.png), or the distortion there is a guess\n";
    text += "\nviews used (RMS error [px], corners):\n";
    for (const ViewError& e : calibration.used)
        text += "  " + e.name + "  " + fixed(e.rms_px, 3) + "  " + std::to_string(e.corners) + "\n";
    text += log::str("\noutliers dropped: ", calibration.dropped.size(), "\n");
    for (const ViewError& e : calibration.dropped)
        text += "  " + e.name + "  " +
                (std::isfinite(e.rms_px) ? fixed(e.rms_px, 3) + " px"
                                         : std::string("too few corners near enough the axis")) +
                "\n";
    if (!inputs.no_board.empty()) {
        text += log::str("\nimages without the board: ", inputs.no_board.size(), "\n");
        for (const std::string& name : inputs.no_board) text += "  " + name + "\n";
    }
    if (!inputs.skipped.empty()) {
        text += log::str("\nfiles that could not be read: ", inputs.skipped.size(), "\n");
        for (const std::string& name : inputs.skipped) text += "  " + name + "\n";
    }
    return text;
}

Status write_outputs(const std::string& folder, const Calibration& calibration, const Coverage& coverage,
                     const std::vector<BoardView>& views, const CalibrationInputs& inputs, const cv::Mat& sample,
                     double undistort_fov_deg) {
    namespace fs = std::filesystem;
    std::error_code ec;
    fs::create_directories(folder, ec);
    if (ec) return make_error("cannot create " + folder + ": " + ec.message());
    const fs::path root(folder);
    if (auto ok = write_text_file((root / "camera.json").string(), camera_block(calibration.camera)); !ok) return ok;
    if (auto ok = write_text_file((root / "report.txt").string(), report_text(calibration, coverage, inputs)); !ok)
        return ok;
    const fs::path heat_file = root / "coverage.png";
    if (!cv::imwrite(heat_file.string(), coverage_heat_map(coverage, views)))
        return make_error("cannot write " + heat_file.string());

    auto camera = vo::CameraModel::create(calibration.camera);
    if (!camera) return camera.error();
    vo::UndistortConfig pinhole;
    pinhole.horizontal_fov_deg = undistort_fov_deg;
    auto undistorter = vo::Undistorter::create(*camera, pinhole);
    if (!undistorter) return make_error("undistorted sample: " + undistorter.message());
    cv::Mat undistorted;
    if (auto ok = undistorter->apply(sample, undistorted); !ok)
        return make_error("undistorted sample: " + ok.message());
    const fs::path undistorted_file = root / "undistorted.png";
    if (!cv::imwrite(undistorted_file.string(), undistorted))
        return make_error("cannot write " + undistorted_file.string());
    return {};
}

}  // namespace kuupvo::calibrate
