#include "vo/annotation/annotated_frame.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/imgproc.hpp>

namespace kuupvo::vo {

namespace {
constexpr int kMinWidth = 64, kMaxWidth = 8192;
// The strip's font at 640 px across, scaled with the width so that the text keeps its share of the frame.
constexpr double kFontScaleAt640 = 0.45;
constexpr int kLineHeightAt640 = 18;

std::string fixed(double value, int decimals) {
    char text[32];
    std::snprintf(text, sizeof text, "%.*f", decimals, value);
    return text;
}
}  // namespace

cv::Scalar point_status_colour(PointStatus status) {
    const auto& c = kPointStatusColours[static_cast<std::size_t>(status)];
    return cv::Scalar(c[0], c[1], c[2]);
}

std::array<std::string, 2> annotation_text(const Odometry& odometry) {
    std::string first = "#" + std::to_string(odometry.sequence) + "  " + std::string(state_name(odometry.state));
    if (odometry.rotation_only) first += " (rotation only)";
    first += "  inliers " + std::to_string(odometry.inliers) + " / " + std::to_string(odometry.features);
    first += "  keyframe " + std::string(odometry.keyframe ? rule_name(odometry.keyframe_rule) : "none");
    first += "  resets " + std::to_string(odometry.reset_counter);

    std::string second;
    if (odometry.metric && odometry.metric->source != ScaleSource::none) {
        const MetricOdometry& metric = *odometry.metric;
        second = "scale " + fixed(metric.metres_per_unit, 3) + " m/unit";
        if (std::isfinite(metric.relative_sigma)) second += " +-" + fixed(metric.relative_sigma * 100, 1) + "%";
        second += " (" + std::string(scale_source_name(metric.source)) + ")";
    } else {
        second = "scale unknown";
    }
    if (odometry.metric && odometry.metric->slip.known) {
        second += "  slip " + fixed(odometry.metric->slip.ratio * 100, 0) + "%";
        if (odometry.metric->slip.slipping) second += " SLIPPING";
    } else {
        second += "  slip unknown";
    }
    second += "  " + fixed(odometry.times[Stage::total], 1) + " ms";
    return {first, second};
}

Result<cv::Mat> annotate_frame(const Odometry& odometry, int width, const cv::Mat& fallback) {
    if (width < kMinWidth || width > kMaxWidth)
        return make_error("annotated frame: width " + std::to_string(width) + " px is not in [" +
                          std::to_string(kMinWidth) + ", " + std::to_string(kMaxWidth) + "]");
    const bool own_view = !odometry.view.image.empty();
    const cv::Mat& source = own_view ? odometry.view.image : fallback;
    if (source.empty())
        return make_error("annotated frame: frame " + std::to_string(odometry.sequence) + " has no image to draw on");
    if (source.depth() != CV_8U || (source.channels() != 1 && source.channels() != 3))
        return make_error("annotated frame: the image is not 8-bit grey or BGR");

    const double scale = static_cast<double>(width) / source.cols;
    const int image_height = std::max(1, static_cast<int>(std::lround(source.rows * scale)));
    const double font_scale = kFontScaleAt640 * width / 640.0;
    const int line_height = std::max(8, static_cast<int>(std::lround(kLineHeightAt640 * width / 640.0)));
    const int strip_height = 2 * line_height + line_height / 2;

    cv::Mat out(image_height + strip_height, width, CV_8UC3, cv::Scalar(24, 24, 24));
    cv::Mat image_area = out.rowRange(0, image_height);
    cv::Mat resized;
    cv::resize(source, resized, image_area.size(), 0, 0, cv::INTER_AREA);
    if (resized.channels() == 1) {
        cv::cvtColor(resized, image_area, cv::COLOR_GRAY2BGR);
    } else {
        resized.copyTo(image_area);
    }

    if (own_view) {
        const int radius = std::max(2, static_cast<int>(std::lround(3 * width / 640.0)));
        for (const FramePoint& p : odometry.view.points) {
            const cv::Point2d at(p.x * scale, p.y * scale);
            const cv::Scalar colour = point_status_colour(p.status);
            if (p.status != PointStatus::fresh) {
                const cv::Point2d from((p.x - p.flow_x) * scale, (p.y - p.flow_y) * scale);
                cv::line(image_area, from, at, colour, 1, cv::LINE_AA);
            }
            cv::circle(image_area, at, radius, colour, p.status == PointStatus::inlier ? cv::FILLED : 1, cv::LINE_AA);
        }
    }

    const std::array<std::string, 2> text = annotation_text(odometry);
    const cv::Scalar state_colour = odometry.state == TrackingState::tracking ? cv::Scalar(120, 255, 120)
                                    : odometry.state == TrackingState::lost   ? cv::Scalar(90, 90, 255)
                                                                              : cv::Scalar(120, 230, 255);
    const int margin = std::max(2, line_height / 3);
    cv::putText(out, text[0], cv::Point(margin, image_height + line_height), cv::FONT_HERSHEY_SIMPLEX, font_scale,
                state_colour, 1, cv::LINE_AA);
    cv::putText(out, text[1], cv::Point(margin, image_height + 2 * line_height + line_height / 4),
                cv::FONT_HERSHEY_SIMPLEX, font_scale, cv::Scalar(230, 230, 230), 1, cv::LINE_AA);
    return out;
}

}  // namespace kuupvo::vo
