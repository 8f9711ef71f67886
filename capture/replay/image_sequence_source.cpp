#include "capture/replay/image_sequence_source.hpp"

#include <opencv2/imgcodecs.hpp>

namespace kuupvo::capture::replay {
namespace {

std::string size_text(cv::Size size) { return std::to_string(size.width) + "x" + std::to_string(size.height); }

/// imread that never throws: a decoder exception on a corrupt file becomes an empty image.
cv::Mat read_image(const std::string& file, int flags) {
    try {
        return cv::imread(file, flags);
    } catch (const cv::Exception&) {
        return {};
    }
}

}  // namespace

Result<std::unique_ptr<FrameSource>> ImageSequenceSource::create(ImageSequence sequence, const ReplayConfig& config) {
    if (sequence.images.empty()) return make_error(sequence.name + ": no images");
    // Grey wanted: decode straight to 8-bit grey. Otherwise keep grey images one-channel and colour ones BGR.
    const int flags = config.colour_to_grey ? cv::IMREAD_GRAYSCALE : cv::IMREAD_ANYCOLOR;

    // The first readable image fixes the size of the sequence; it must agree with the calibration.
    cv::Mat first;
    std::size_t first_index = 0;
    for (; first_index < sequence.images.size() && first.empty(); ++first_index) {
        first = read_image(sequence.images[first_index].file, flags);
    }
    if (first.empty()) {
        return make_error(sequence.name + ": none of the " + std::to_string(sequence.images.size()) +
                          " images can be read (first: " + sequence.images.front().file + ")");
    }
    const cv::Size size = first.size();
    if (sequence.calibration) {
        CameraCalibration& calibration = *sequence.calibration;
        if (sequence.calibration_size_from_images) {
            calibration.width = size.width;
            calibration.height = size.height;
        } else if (calibration.width != size.width || calibration.height != size.height) {
            return make_error(sequence.images[first_index - 1].file + ": image is " + size_text(size) +
                              " but the calibration of " + sequence.name + " is for " +
                              size_text(cv::Size(calibration.width, calibration.height)));
        }
    }
    return std::unique_ptr<FrameSource>(new ImageSequenceSource(std::move(sequence), flags, size));
}

ImageSequenceSource::ImageSequenceSource(ImageSequence sequence, int imread_flags, cv::Size image_size)
    : sequence_(std::move(sequence)), imread_flags_(imread_flags), image_size_(image_size) {}

std::optional<double> ImageSequenceSource::nominal_fps() const {
    const auto& images = sequence_.images;
    if (images.size() < 2) return std::nullopt;
    const double span_s = seconds_between(images.back().time, images.front().time);
    if (!(span_s > 0)) return std::nullopt;
    return static_cast<double>(images.size() - 1) / span_s;
}

Result<NextFrame> ImageSequenceSource::next(Frame& frame) {
    while (next_index_ < sequence_.images.size()) {
        const std::size_t index = next_index_++;
        const SequenceImage& entry = sequence_.images[index];
        cv::Mat image = read_image(entry.file, imread_flags_);
        std::string problem;
        if (image.empty()) {
            problem = "cannot be read or decoded";
        } else if (image.size() != image_size_) {
            problem = "is " + size_text(image.size()) + ", the sequence is " + size_text(image_size_);
        }
        if (!problem.empty()) {
            ++counters_.images_skipped;
            skip_warnings_.warn("replay", log::str(sequence_.name, ": skipped frame ", index, ": ", entry.file, " ",
                                                   problem, " (", counters_.images_skipped, " skipped so far)"));
            continue;
        }
        frame.image = std::move(image);
        frame.capture_time = entry.time;
        frame.sequence = index;
        frame.source = sequence_.name;
        ++counters_.frames_delivered;
        return NextFrame::frame;
    }
    return NextFrame::end_of_stream;
}

}  // namespace kuupvo::capture::replay
