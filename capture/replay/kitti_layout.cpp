// KITTI odometry layout: image_0/ (left grey) or image_2/ (left colour), times.txt, calib.txt. The images are
// rectified, so the camera is the pinhole of the projection matrix P0 (P2 for image_2) without distortion.
#include <array>

#include "capture/replay/image_files.hpp"
#include "capture/replay/layouts.hpp"
#include "capture/replay/text_lines.hpp"

namespace fs = std::filesystem;

namespace kuupvo::capture::replay {
namespace {

/// The camera folders in order of preference, with the projection matrix that belongs to each.
struct KittiCamera {
    const char* folder;
    const char* projection;
};
constexpr std::array<KittiCamera, 2> kKittiCameras{{{"image_0", "P0"}, {"image_2", "P2"}}};

const KittiCamera* find_camera(const fs::path& path) {
    for (const auto& camera : kKittiCameras) {
        if (fs::is_directory(path / camera.folder)) return &camera;
    }
    return nullptr;
}

/// Reads calib.txt ("NAME: n n n ..." per line, every number checked) and returns the pinhole of `projection`.
Result<CameraCalibration> read_kitti_calibration(const std::string& file, const std::string& projection) {
    auto lines = read_data_lines(file);
    if (!lines) return lines.error();
    std::optional<std::array<double, 12>> P;
    for (const auto& line : *lines) {
        const auto colon = line.text.find(':');
        if (colon == std::string::npos)
            return line_error(file, line, "expected 'NAME: numbers', got '" + line.text + "'");
        const auto key_fields = split_fields(line.text.substr(0, colon));
        if (key_fields.size() != 1) return line_error(file, line, "expected one name before ':'");
        const std::string& key = key_fields.front();
        const auto fields = split_fields(line.text.substr(colon + 1));
        std::vector<double> numbers(fields.size());
        for (std::size_t i = 0; i < fields.size(); ++i) {
            if (!parse_double(fields[i], numbers[i])) {
                return line_error(file, line, key + ": '" + fields[i] + "' is not a number");
            }
        }
        if (key != projection) continue;
        if (numbers.size() != 12) {
            return line_error(file, line,
                              key + ": expected 12 numbers (a 3x4 matrix), got " + std::to_string(numbers.size()));
        }
        std::array<double, 12> matrix{};
        std::copy(numbers.begin(), numbers.end(), matrix.begin());
        if (!(matrix[0] > 0 && matrix[5] > 0) || matrix[10] != 1.0) {
            return line_error(file, line, key + ": not a rectified projection matrix (needs fx, fy > 0, P[2][2] = 1)");
        }
        P = matrix;
    }
    if (!P) return make_error(file + ": no " + projection + " line");
    CameraCalibration calibration;
    calibration.model = CameraModelType::pinhole_radtan;
    calibration.fx = (*P)[0];
    calibration.fy = (*P)[5];
    calibration.cx = (*P)[2];
    calibration.cy = (*P)[6];
    calibration.distortion.clear();
    return calibration;
}

}  // namespace

bool is_kitti_layout(const fs::path& path) {
    return find_camera(path) && fs::is_regular_file(path / "times.txt") && fs::is_regular_file(path / "calib.txt");
}

SourceResult open_kitti(const fs::path& path, const ReplayConfig& config) {
    const KittiCamera* camera = find_camera(path);
    if (!camera) return make_error(path.string() + ": KITTI layout needs image_0/ or image_2/");
    auto images = timed_images(path / camera->folder, path / "times.txt", 0);
    if (!images) return images.error();
    auto calibration = read_kitti_calibration((path / "calib.txt").string(), camera->projection);
    if (!calibration) return calibration.error();

    ImageSequence sequence;
    sequence.name = "kitti:" + path.string();
    sequence.images = std::move(*images);
    sequence.calibration = std::move(*calibration);
    sequence.calibration_size_from_images = true;
    return ImageSequenceSource::create(std::move(sequence), config);
}

}  // namespace kuupvo::capture::replay
