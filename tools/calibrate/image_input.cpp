#include "tools/calibrate/image_input.hpp"

#include <filesystem>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "capture/replay/image_files.hpp"
#include "capture/replay/open_replay.hpp"
#include "common/log.hpp"

namespace kuupvo::calibrate {
namespace {

namespace fs = std::filesystem;

/// The first image fixes the size; a later one of another size is an error, as the intrinsics hold for one
/// sensor mode only.
Status check_size(InputSummary& summary, const InputImage& image, std::string& first_name) {
    if (summary.images == 0) {
        summary.size = image.grey.size();
        first_name = image.name;
        return {};
    }
    if (image.grey.size() == summary.size) return {};
    return make_error(log::str("inconsistent image sizes: ", image.name, " is ", image.grey.cols, "x", image.grey.rows,
                               " but ", first_name, " is ", summary.size.width, "x", summary.size.height,
                               "; calibrate one camera mode at a time"));
}

Result<InputSummary> folder_images(const fs::path& folder, const std::function<void(const InputImage&)>& use) {
    auto files = capture::replay::list_image_files(folder);
    if (!files) return make_error("cannot read the image folder " + files.message());
    InputSummary summary;
    std::string first_name;
    for (const std::string& file : *files) {
        InputImage image{fs::path(file).filename().string(), cv::imread(file, cv::IMREAD_GRAYSCALE)};
        if (image.grey.empty()) {
            summary.skipped.push_back(image.name);
            continue;
        }
        if (auto ok = check_size(summary, image, first_name); !ok) return ok.error();
        use(image);
        ++summary.images;
    }
    if (summary.images == 0)
        return make_error(log::str("cannot read the image folder ", folder.string(), ": none of its ", files->size(),
                                   " image files could be decoded"));
    return summary;
}

Result<InputSummary> video_frames(const fs::path& file, int every, const std::function<void(const InputImage&)>& use) {
    capture::ReplayConfig config;
    config.format = capture::ReplayFormat::video;
    auto source = capture::open_replay(file, config);
    if (!source) return source.error();
    InputSummary summary;
    std::string first_name;
    Frame frame;
    while (true) {
        auto next = (*source)->next(frame);
        if (!next) return next.error();
        if (*next == capture::NextFrame::end_of_stream) break;
        if (frame.sequence % static_cast<std::uint64_t>(every) != 0) continue;
        InputImage image{log::str("frame ", frame.sequence), frame.image};
        if (image.grey.channels() != 1) cv::cvtColor(frame.image, image.grey, cv::COLOR_BGR2GRAY);
        if (auto ok = check_size(summary, image, first_name); !ok) return ok.error();
        use(image);
        ++summary.images;
    }
    if (summary.images == 0) return make_error(file.string() + ": the video holds no decodable frame");
    return summary;
}

}  // namespace

Result<InputSummary> for_each_image(const std::string& path, int every,
                                    const std::function<void(const InputImage&)>& use) {
    std::error_code ec;
    const fs::path input(path);
    if (fs::is_directory(input, ec)) return folder_images(input, use);
    if (fs::is_regular_file(input, ec)) return video_frames(input, every, use);
    if (!fs::exists(input, ec)) return make_error(path + ": no such folder or video file");
    return make_error(path + ": neither a folder of images nor a video file");
}

}  // namespace kuupvo::calibrate
