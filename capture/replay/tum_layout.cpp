// TUM layouts. The RGB-D benchmark: rgb.txt with "timestamp file" lines (seconds, path relative to the dataset
// folder). The monocular benchmark: images/, times.txt ("id time exposure") and camera.txt in DSO's format:
//     [Model] fx fy cx cy [params...]      Model: Pinhole, RadTan, EquiDistant/KannalaBrandt, FOV (the default)
//     width height                         size of the images in images/ (DSO's later lines, its output, are ignored)
// with fx..cy relative to the size when cx and cy are both below 1 (DSO's convention, pixel centres at integers).
#include "capture/replay/image_files.hpp"
#include "capture/replay/layouts.hpp"
#include "capture/replay/text_lines.hpp"

namespace fs = std::filesystem;

namespace kuupvo::capture::replay {
namespace {

Result<std::vector<SequenceImage>> read_rgb_txt(const fs::path& path) {
    const std::string file = (path / "rgb.txt").string();
    auto lines = read_data_lines(file);
    if (!lines) return lines.error();
    if (lines->empty()) return make_error(file + ": lists no images");
    std::vector<SequenceImage> images;
    std::vector<Timestamp> times;
    for (const auto& line : *lines) {
        const auto fields = split_fields(line.text);
        double seconds = 0;
        if (fields.size() != 2 || !parse_double(fields[0], seconds)) {
            return line_error(file, line, "expected 'timestamp file', got '" + line.text + "'");
        }
        images.push_back(SequenceImage{(path / fields[1]).string(), Timestamp::from_seconds(seconds)});
        times.push_back(images.back().time);
    }
    if (auto increasing = check_increasing(file, *lines, times); !increasing) return increasing.error();
    return images;
}

Result<CameraCalibration> read_camera_txt(const std::string& file) {
    auto lines = read_data_lines(file);
    if (!lines) return lines.error();
    if (lines->size() < 2) return make_error(file + ": expected the intrinsics line and the 'width height' line");
    const TextLine& intrinsics_line = (*lines)[0];
    const TextLine& size_line = (*lines)[1];

    auto fields = split_fields(intrinsics_line.text);
    std::string model = "FOV";
    if (!fields.empty()) {
        double unused = 0;
        if (!parse_double(fields.front(), unused)) {
            model = fields.front();
            fields.erase(fields.begin());
        }
    }
    std::vector<double> values(fields.size());
    for (std::size_t i = 0; i < fields.size(); ++i) {
        if (!parse_double(fields[i], values[i])) {
            return line_error(file, intrinsics_line, "'" + fields[i] + "' is not a number");
        }
    }

    CameraCalibration calibration;
    const auto expect_count = [&](std::size_t low, std::size_t high) -> Status {
        if (values.size() >= low && values.size() <= high) return {};
        return line_error(file, intrinsics_line,
                          model + " takes " + std::to_string(low) + (low == high ? "" : " or " + std::to_string(high)) +
                              " numbers, got " + std::to_string(values.size()));
    };
    if (model == "FOV" || model == "Pinhole") {
        // FOV with omega = 0, and DSO's Pinhole (fifth number 0, or left out), is a plain pinhole.
        if (auto count = expect_count(model == "FOV" ? 5 : 4, 5); !count) return count.error();
        if (values.size() == 5 && values[4] != 0.0) {
            return line_error(file, intrinsics_line,
                              model + " with omega = " + fields[4] +
                                  ": the FOV model is not supported (only omega = 0)");
        }
        calibration.model = CameraModelType::pinhole_radtan;
    } else if (model == "RadTan") {
        if (auto count = expect_count(8, 8); !count) return count.error();
        calibration.model = CameraModelType::pinhole_radtan;
        calibration.distortion.assign(values.begin() + 4, values.end());
    } else if (model == "EquiDistant" || model == "KannalaBrandt") {
        if (auto count = expect_count(8, 8); !count) return count.error();
        calibration.model = CameraModelType::kannala_brandt;
        calibration.distortion.assign(values.begin() + 4, values.end());
    } else {
        return line_error(file, intrinsics_line,
                          "unknown camera model '" + model + "' (Pinhole, RadTan, EquiDistant, KannalaBrandt, FOV)");
    }

    const auto size_fields = split_fields(size_line.text);
    std::int64_t width = 0, height = 0;
    if (size_fields.size() != 2 || !parse_int64(size_fields[0], width) || !parse_int64(size_fields[1], height) ||
        width < 1 || height < 1 || width > 16384 || height > 16384) {
        return line_error(file, size_line, "expected 'width height' in pixels, got '" + size_line.text + "'");
    }
    calibration.width = static_cast<int>(width);
    calibration.height = static_cast<int>(height);

    double fx = values[0], fy = values[1], cx = values[2], cy = values[3];
    if (cx < 1 && cy < 1) {
        fx *= calibration.width;
        fy *= calibration.height;
        cx = cx * calibration.width - 0.5;
        cy = cy * calibration.height - 0.5;
    }
    if (!(fx > 0 && fy > 0)) return line_error(file, intrinsics_line, "fx and fy must be > 0");
    calibration.fx = fx;
    calibration.fy = fy;
    calibration.cx = cx;
    calibration.cy = cy;
    return calibration;
}

}  // namespace

bool is_tum_layout(const fs::path& path) {
    return fs::is_regular_file(path / "rgb.txt") ||
           (fs::is_directory(path / "images") && fs::is_regular_file(path / "times.txt") &&
            fs::is_regular_file(path / "camera.txt"));
}

SourceResult open_tum(const fs::path& path, const ReplayConfig& config) {
    ImageSequence sequence;
    sequence.name = "tum:" + path.string();
    if (fs::is_regular_file(path / "rgb.txt")) {
        auto images = read_rgb_txt(path);
        if (!images) return images.error();
        sequence.images = std::move(*images);
    } else {
        auto images = timed_images(path / "images", path / "times.txt", 1);
        if (!images) return images.error();
        sequence.images = std::move(*images);
    }
    if (fs::is_regular_file(path / "camera.txt")) {
        auto calibration = read_camera_txt((path / "camera.txt").string());
        if (!calibration) return calibration.error();
        sequence.calibration = std::move(*calibration);
    }
    return ImageSequenceSource::create(std::move(sequence), config);
}

}  // namespace kuupvo::capture::replay
