// A video file, decoded with cv::VideoCapture. Frames are timed from t = 0 at the container's frame rate, or at
// replay.fps when the container gives none.
#include <algorithm>
#include <array>
#include <cmath>
#include <string_view>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <opencv2/videoio/registry.hpp>

#include "capture/replay/image_files.hpp"
#include "capture/replay/layouts.hpp"
#include "common/log.hpp"

namespace fs = std::filesystem;

namespace kuupvo::capture::replay {
namespace {

/// Tries the backends that read files, in order. CAP_ANY would also probe camera backends, whose libraries leak
/// memory when handed a file name that is no video.
bool open_file(cv::VideoCapture& capture, const std::string& file) {
    for (const auto backend : {cv::CAP_FFMPEG, cv::CAP_GSTREAMER, cv::CAP_OPENCV_MJPEG}) {
        if (cv::videoio_registry::hasBackend(backend) && capture.open(file, backend) && capture.isOpened()) return true;
    }
    return false;
}

class VideoSource final : public FrameSource {
public:
    static SourceResult create(const fs::path& file, const ReplayConfig& config) {
        const std::string name = "video:" + file.string();
        auto source = std::unique_ptr<VideoSource>(new VideoSource(name, config.colour_to_grey));
        try {
            if (!open_file(source->capture_, file.string())) {
                return make_error(file.string() + ": cannot open as a video");
            }
            const double container_fps = source->capture_.get(cv::CAP_PROP_FPS);
            source->rate_hz_ = std::isfinite(container_fps) && container_fps > 0 ? container_fps : config.fps;
            const double count = source->capture_.get(cv::CAP_PROP_FRAME_COUNT);
            if (std::isfinite(count) && count >= 1)
                source->frame_count_ = static_cast<std::size_t>(std::llround(count));
            // Decode the first frame now, so that a file with no decodable frame fails at open.
            if (!source->capture_.read(source->pending_) || source->pending_.empty()) {
                return make_error(file.string() + ": the video holds no decodable frame");
            }
        } catch (const cv::Exception& e) {
            return make_error(file.string() + ": cannot decode: " + e.err);
        }
        return std::unique_ptr<FrameSource>(std::move(source));
    }

    Result<NextFrame> next(Frame& frame) override {
        cv::Mat image;  // a fresh buffer each time: a caller may still hold the previous frame's pixels
        if (!pending_.empty()) {
            image = std::move(pending_);
            pending_ = cv::Mat();
        } else if (!ended_) {
            try {
                if (!capture_.read(image)) image = cv::Mat();
            } catch (const cv::Exception& e) {
                log::warn("replay", name_ + ": decoding stopped: " + e.err);
                image = cv::Mat();
            }
        }
        if (image.empty()) {
            if (!ended_ && frame_count_ && next_index_ < *frame_count_) {
                log::warn("replay", log::str(name_, ": ended after ", next_index_, " of the ", *frame_count_,
                                             " frames the container announced"));
            }
            ended_ = true;
            return NextFrame::end_of_stream;
        }
        if (colour_to_grey_ && image.channels() != 1) {
            cv::Mat grey;
            cv::cvtColor(image, grey, image.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
            image = grey;
        }
        frame.image = std::move(image);
        frame.capture_time = Timestamp::from_seconds(static_cast<double>(next_index_) / rate_hz_);
        frame.sequence = next_index_++;
        frame.source = name_;
        ++counters_.frames_delivered;
        return NextFrame::frame;
    }

    const std::string& name() const override { return name_; }
    std::optional<CameraCalibration> calibration() const override { return std::nullopt; }
    std::optional<std::size_t> frame_count() const override { return frame_count_; }
    std::optional<double> nominal_fps() const override { return rate_hz_; }
    FrameSourceCounters counters() const override { return counters_; }

private:
    VideoSource(std::string name, bool colour_to_grey) : name_(std::move(name)), colour_to_grey_(colour_to_grey) {}

    std::string name_;
    bool colour_to_grey_;
    cv::VideoCapture capture_;
    double rate_hz_ = 0;
    std::optional<std::size_t> frame_count_;
    cv::Mat pending_;  ///< the frame decoded at open, delivered first
    bool ended_ = false;
    std::uint64_t next_index_ = 0;
    FrameSourceCounters counters_;
};

}  // namespace

bool is_video_file(const fs::path& path) {
    static constexpr std::array<std::string_view, 13> kExtensions{
        ".avi", ".mp4", ".mkv", ".mov", ".webm", ".mpg", ".mpeg", ".m4v", ".wmv", ".flv", ".ogv", ".mjpeg", ".mjpg"};
    const std::string extension = lowercase_extension(path);
    return fs::is_regular_file(path) &&
           std::find(kExtensions.begin(), kExtensions.end(), extension) != kExtensions.end();
}

SourceResult open_video(const fs::path& path, const ReplayConfig& config) {
    if (!fs::is_regular_file(path)) return make_error(path.string() + ": not a video file");
    return VideoSource::create(path, config);
}

}  // namespace kuupvo::capture::replay
