#include "daemon/annotation_sinks.hpp"

#include <cstdio>
#include <filesystem>
#include <memory>
#include <system_error>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

namespace kuupvo::daemon {

namespace fs = std::filesystem;

namespace {

bool is_video_name(const fs::path& path) {
    const std::string extension = path.extension().string();
    return extension == ".mp4" || extension == ".avi" || extension == ".mkv";
}

/// The video, opened when the first frame gives its size.
class VideoOut {
public:
    VideoOut(std::string path, double fps) : path_(std::move(path)), fps_(fps) {}

    Status write(const cv::Mat& frame) {
        if (!writer_.isOpened()) {
            const bool avi = fs::path(path_).extension() == ".avi";
            const int fourcc =
                avi ? cv::VideoWriter::fourcc('M', 'J', 'P', 'G') : cv::VideoWriter::fourcc('m', 'p', '4', 'v');
            if (!writer_.open(path_, fourcc, fps_, frame.size()))
                return make_error("--annotated-video: OpenCV cannot write the video " + path_ +
                                  " (write a folder of PNGs instead: give a path without .mp4, .avi or .mkv)");
            size_ = frame.size();
        }
        // The video's size is its first frame's; a frame of another size (a source that changed resolution) is
        // scaled to it.
        if (frame.size() == size_) {
            writer_.write(frame);
        } else {
            cv::Mat fitted;
            cv::resize(frame, fitted, size_);
            writer_.write(fitted);
        }
        return {};
    }

private:
    std::string path_;
    double fps_;
    cv::VideoWriter writer_;
    cv::Size size_;
};

}  // namespace

Result<bot_core::image_t> preview_message(const cv::Mat& annotated, Timestamp capture_time, int jpeg_quality) {
    bot_core::image_t message{};
    std::vector<unsigned char> jpeg;
    if (!cv::imencode(".jpg", annotated, jpeg, {cv::IMWRITE_JPEG_QUALITY, jpeg_quality}))
        return make_error("preview: OpenCV could not encode the frame as JPEG");
    message.utime = capture_time.microseconds();
    message.width = annotated.cols;
    message.height = annotated.rows;
    message.row_stride = annotated.cols * annotated.channels();
    message.pixelformat = bot_core::image_t::PIXEL_FORMAT_MJPEG;
    message.size = static_cast<std::int32_t>(jpeg.size());
    message.data = std::move(jpeg);
    message.nmetadata = 0;
    return message;
}

AnnotationWorker::Sink lcm_preview_sink(ipc::LcmPublisher& lcm, const PreviewConfig& config) {
    return [&lcm, channel = config.channel, quality = config.jpeg_quality](const vo::Odometry& odometry,
                                                                           const cv::Mat& annotated) -> Status {
        auto message = preview_message(annotated, odometry.capture_time, quality);
        if (!message) return message.error();
        return lcm.publish_image(channel, *message);
    };
}

Result<AnnotationWorker::Sink> annotated_replay_sink(const std::string& out, double fps) {
    const fs::path path(out);
    std::error_code error;
    if (is_video_name(path)) {
        const fs::path folder = path.parent_path().empty() ? fs::path(".") : path.parent_path();
        if (!fs::is_directory(folder, error))
            return make_error("--annotated-video: the folder " + folder.string() + " of " + out + " does not exist");
        auto video = std::make_shared<VideoOut>(out, fps);
        return AnnotationWorker::Sink(
            [video](const vo::Odometry&, const cv::Mat& annotated) { return video->write(annotated); });
    }
    if (fs::exists(path, error)) {
        if (!fs::is_directory(path, error))
            return make_error("--annotated-video: " + out +
                              " is a file; give a new or empty folder, or a .mp4, .avi or .mkv name");
        if (!fs::is_empty(path, error))
            return make_error("--annotated-video: the folder " + out +
                              " is not empty (its frames would mix with this run's)");
    } else if (!fs::create_directories(path, error)) {
        return make_error("--annotated-video: cannot make the folder " + out + ": " + error.message());
    }
    return AnnotationWorker::Sink([path](const vo::Odometry& odometry, const cv::Mat& annotated) -> Status {
        char name[40];
        std::snprintf(name, sizeof name, "frame_%06llu.png", static_cast<unsigned long long>(odometry.sequence));
        const fs::path file = path / name;
        if (!cv::imwrite(file.string(), annotated)) return make_error("cannot write " + file.string());
        return {};
    });
}

}  // namespace kuupvo::daemon
