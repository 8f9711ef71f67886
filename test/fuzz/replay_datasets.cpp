// libFuzzer target: the text files of each replay layout (KITTI times.txt and calib.txt, TUM rgb.txt and camera.txt,
// EuRoC data.csv and sensor.yaml, kuupvo-synth camera.json and times.txt) and wheel_odometry.txt. The first byte
// picks the file, the rest is its content; the dataset's other files are valid, so the reader gets that far. A bad
// file must give an error, never an exception, an abort or a fault.
#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string_view>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "capture/replay/open_replay.hpp"
#include "capture/replay/wheel_odometry_file.hpp"
#include "test/fuzz/fuzz_files.hpp"

namespace {

namespace fs = std::filesystem;

// Each layout's valid files, 16x16 pixels; the picked one is overwritten with the fuzzer's bytes.
struct ValidFile {
    const char* layout;
    const char* path;
    std::string_view content;
};
constexpr std::array<ValidFile, 9> kValid{{
    {"kitti", "times.txt", "0.0\n0.05\n"},
    {"kitti", "calib.txt", "P0: 10 0 8 0 0 10 8 0 0 0 1 0\n"},
    {"tum", "rgb.txt", "# timestamp filename\n1.0 rgb/a.png\n1.05 rgb/b.png\n"},
    {"tum", "camera.txt", "Pinhole 10 10 8 8 0\n16 16\n"},
    {"euroc", "mav0/cam0/data.csv", "#timestamp [ns],filename\n1000000000,a.png\n1050000000,b.png\n"},
    {"euroc", "mav0/cam0/sensor.yaml",
     "%YAML:1.0\ncamera_model: pinhole\ndistortion_model: radial-tangential\nresolution: [16, 16]\n"
     "intrinsics: [10, 10, 8, 8]\ndistortion_coefficients: [0, 0, 0, 0]\n"
     "T_BS:\n  rows: 4\n  cols: 4\n  data: [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]\n"},
    {"synthetic", "camera.json",
     R"({"camera": {"model": "pinhole_radtan", "width": 16, "height": 16, "fx": 10, "fy": 10, "cx": 8, "cy": 8}})"},
    {"synthetic", "times.txt", "0.0\n0.05\n"},
    {"synthetic", "wheel_odometry.txt", "# time [s] distance [m]\n0.0 0.0\n0.05 0.01\n"},
}};

// Where each layout keeps its two images.
constexpr std::array<std::pair<const char*, const char*>, 4> kImageFolders{{
    {"kitti", "image_0"},
    {"tum", "rgb"},
    {"euroc", "mav0/cam0/data"},
    {"synthetic", "image_0"},
}};

fs::path dataset(const char* layout) { return kuupvo::fuzz::scratch_folder() / layout; }

void write_images() {
    const cv::Mat image(16, 16, CV_8UC1, cv::Scalar(128));
    for (const auto& [layout, folder] : kImageFolders) {
        fs::create_directories(dataset(layout) / folder);
        const bool numbered = std::string_view(layout) == "kitti" || std::string_view(layout) == "synthetic";
        cv::imwrite((dataset(layout) / folder / (numbered ? "000000.png" : "a.png")).string(), image);
        cv::imwrite((dataset(layout) / folder / (numbered ? "000001.png" : "b.png")).string(), image);
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    static const bool images_written = (write_images(), true);
    (void)images_written;
    if (size == 0) return 0;
    const ValidFile& picked = kValid[data[0] % kValid.size()];
    for (const ValidFile& file : kValid) {
        if (std::string_view(file.layout) != picked.layout) continue;
        kuupvo::fuzz::write_file(dataset(file.layout) / file.path,
                                 &file == &picked ? kuupvo::fuzz::as_text(data + 1, size - 1) : file.content);
    }
    if (std::string_view(picked.path) == "wheel_odometry.txt") {
        (void)kuupvo::capture::read_wheel_odometry_file(dataset(picked.layout) / picked.path);
        return 0;
    }
    auto source = kuupvo::capture::open_replay(dataset(picked.layout), kuupvo::capture::ReplayConfig{});
    if (source) {
        kuupvo::Frame frame;
        (void)(*source)->next(frame);
    }
    return 0;
}
