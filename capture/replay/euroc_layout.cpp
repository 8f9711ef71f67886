// EuRoC MAV layout (ASL format): cam0/data.csv lists "timestamp [ns],filename" of the images in cam0/data/, and
// cam0/sensor.yaml gives the intrinsics, the distortion and T_BS (sensor to body).
#include <array>

#include <opencv2/core.hpp>

#include "capture/replay/image_sequence_source.hpp"
#include "capture/replay/layouts.hpp"
#include "capture/replay/text_lines.hpp"
#include "common/log.hpp"

namespace fs = std::filesystem;

namespace kuupvo::capture::replay {
namespace {

/// The camera folder: the path itself, its cam0/, or its mav0/cam0/.
std::optional<fs::path> find_camera_folder(const fs::path& path) {
    for (const fs::path& candidate : {path / "mav0" / "cam0", path / "cam0", path}) {
        if (fs::is_regular_file(candidate / "data.csv") && fs::is_directory(candidate / "data")) return candidate;
    }
    return std::nullopt;
}

Result<std::vector<SequenceImage>> read_data_csv(const fs::path& camera_folder) {
    const std::string file = (camera_folder / "data.csv").string();
    auto lines = read_data_lines(file);
    if (!lines) return lines.error();
    if (lines->empty()) return make_error(file + ": lists no images");
    std::vector<SequenceImage> images;
    std::vector<Timestamp> times;
    for (const auto& line : *lines) {
        const auto fields = split_fields(line.text);
        std::int64_t ns = 0;
        if (fields.size() != 2 || !parse_int64(fields[0], ns)) {
            return line_error(file, line, "expected 'timestamp [ns],filename', got '" + line.text + "'");
        }
        images.push_back(SequenceImage{(camera_folder / "data" / fields[1]).string(), Timestamp::from_ns(ns)});
        times.push_back(images.back().time);
    }
    if (auto increasing = check_increasing(file, *lines, times); !increasing) return increasing.error();
    return images;
}

/// A list of numbers under `key`: exactly `count` of them, or any number when `count` is nullopt.
Result<std::vector<double>> read_numbers(const cv::FileNode& node, const std::string& file, const std::string& key,
                                         std::optional<std::size_t> count) {
    if (node.empty() || !node.isSeq() || (count && node.size() != *count)) {
        return make_error(file + ": " + key + ": expected a list of " +
                          (count ? std::to_string(*count) + " " : std::string()) + "numbers");
    }
    std::vector<double> numbers;
    for (const auto& item : node) {
        if (!item.isReal() && !item.isInt())
            return make_error(file + ": " + key + ": holds a value that is not a number");
        numbers.push_back(static_cast<double>(item));
    }
    return numbers;
}

Result<std::string> read_string(const cv::FileNode& node, const std::string& file, const std::string& key) {
    if (node.empty() || !node.isString()) return make_error(file + ": " + key + ": expected a string");
    return static_cast<std::string>(node);
}

struct SensorYaml {
    CameraCalibration calibration;
    Pose T_b_c;
};

Result<SensorYaml> parse_sensor_yaml(const cv::FileStorage& yaml, const std::string& file) {
    SensorYaml sensor;
    CameraCalibration& calibration = sensor.calibration;

    auto camera_model = read_string(yaml["camera_model"], file, "camera_model");
    if (!camera_model) return camera_model.error();
    if (*camera_model != "pinhole")
        return make_error(file + ": camera_model: '" + *camera_model + "' is not 'pinhole'");

    auto distortion_model = read_string(yaml["distortion_model"], file, "distortion_model");
    if (!distortion_model) return distortion_model.error();
    if (*distortion_model == "radial-tangential" || *distortion_model == "radtan") {
        calibration.model = CameraModelType::pinhole_radtan;
    } else if (*distortion_model == "equidistant") {
        calibration.model = CameraModelType::kannala_brandt;
    } else {
        return make_error(file + ": distortion_model: '" + *distortion_model +
                          "' is not one of: radial-tangential, radtan, equidistant");
    }

    auto resolution = read_numbers(yaml["resolution"], file, "resolution", 2);
    if (!resolution) return resolution.error();
    calibration.width = static_cast<int>((*resolution)[0]);
    calibration.height = static_cast<int>((*resolution)[1]);
    if (calibration.width < 1 || calibration.height < 1) return make_error(file + ": resolution: must be positive");

    auto intrinsics = read_numbers(yaml["intrinsics"], file, "intrinsics", 4);
    if (!intrinsics) return intrinsics.error();
    calibration.fx = (*intrinsics)[0];
    calibration.fy = (*intrinsics)[1];
    calibration.cx = (*intrinsics)[2];
    calibration.cy = (*intrinsics)[3];
    if (!(calibration.fx > 0 && calibration.fy > 0)) return make_error(file + ": intrinsics: fu and fv must be > 0");

    auto distortion = read_numbers(yaml["distortion_coefficients"], file, "distortion_coefficients", std::nullopt);
    if (!distortion) return distortion.error();
    calibration.distortion = std::move(*distortion);
    if (!calibration.distortion_size_ok()) {
        return make_error(file + ": distortion_coefficients: " + std::to_string(calibration.distortion.size()) +
                          " coefficients do not fit " + *distortion_model + " (radtan: 4 or 5, equidistant: 4)");
    }

    auto T_BS = read_numbers(yaml["T_BS"]["data"], file, "T_BS.data", 16);
    if (!T_BS) return T_BS.error();
    Eigen::Matrix<double, 3, 4> Rt;
    for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 4; ++c) Rt(r, c) = (*T_BS)[static_cast<std::size_t>(4 * r + c)];
    }
    const double det = Rt.leftCols<3>().determinant();
    if (std::abs(det - 1.0) > 1e-3) {
        return make_error(file + ": T_BS: the rotation part has determinant " + std::to_string(det) + ", not 1");
    }
    sensor.T_b_c = Pose::from_matrix(Rt);
    return sensor;
}

Result<SensorYaml> read_sensor_yaml(const std::string& file) {
    try {
        cv::FileStorage yaml(file, cv::FileStorage::READ | cv::FileStorage::FORMAT_YAML);
        if (!yaml.isOpened()) return make_error(file + ": cannot open");
        return parse_sensor_yaml(yaml, file);
    } catch (const cv::Exception& e) {
        return make_error(file + ": cannot parse: " + e.err);  // OpenCV's message names the line
    } catch (const std::exception& e) {
        // OpenCV 4.6's parser lets some malformed input through as a std::length_error.
        return make_error(file + ": cannot parse: " + e.what());
    }
}

}  // namespace

bool is_euroc_layout(const fs::path& path) { return find_camera_folder(path).has_value(); }

SourceResult open_euroc(const fs::path& path, const ReplayConfig& config) {
    const auto camera_folder = find_camera_folder(path);
    if (!camera_folder) return make_error(path.string() + ": EuRoC layout needs [mav0/]cam0/data.csv and data/");
    auto images = read_data_csv(*camera_folder);
    if (!images) return images.error();

    ImageSequence sequence;
    sequence.name = "euroc:" + path.string();
    sequence.images = std::move(*images);
    const fs::path yaml_file = *camera_folder / "sensor.yaml";
    if (fs::exists(yaml_file)) {
        auto sensor = read_sensor_yaml(yaml_file.string());
        if (!sensor) return sensor.error();
        sequence.calibration = sensor->calibration;
        sequence.T_b_c = sensor->T_b_c;
    } else {
        log::warn("replay", yaml_file.string() + " is missing: the config's camera block gives the calibration");
    }
    return ImageSequenceSource::create(std::move(sequence), config);
}

}  // namespace kuupvo::capture::replay
