#pragma once
// The FrameSource behind every image-file layout (KITTI, EuRoC, TUM, image folder, kuupvo-synth): each layout's
// reader lists the images with their times and what calibration it found, and this class reads them in order.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/types.hpp>

#include "capture/frame_source.hpp"
#include "capture/replay/replay_config.hpp"
#include "common/log.hpp"

namespace kuupvo::capture::replay {

struct SequenceImage {
    std::string file;
    Timestamp time;  ///< on the dataset's clock
};

/// What a layout's reader found.
struct ImageSequence {
    std::string name;                   ///< e.g. "kitti:/data/00"
    std::vector<SequenceImage> images;  ///< in replay order, times strictly increasing
    std::optional<CameraCalibration> calibration;
    bool calibration_size_from_images = false;  ///< the calibration file gives no image size (KITTI): take it
                                                ///< from the first readable image
    std::optional<Pose> T_b_c;                  ///< camera to body, where the layout gives it
};

class ImageSequenceSource final : public FrameSource {
public:
    /// Fails when there is no image, when no image can be read at all, or when the first readable image's size
    /// disagrees with the calibration. Images after that one which fail to read are skipped during replay.
    static Result<std::unique_ptr<FrameSource>> create(ImageSequence sequence, const ReplayConfig& config);

    Result<NextFrame> next(Frame& frame) override;
    const std::string& name() const override { return sequence_.name; }
    std::optional<CameraCalibration> calibration() const override { return sequence_.calibration; }
    std::optional<Pose> T_b_c() const override { return sequence_.T_b_c; }
    std::optional<std::size_t> frame_count() const override { return sequence_.images.size(); }
    /// Frames over the time the listed images span.
    std::optional<double> nominal_fps() const override;
    FrameSourceCounters counters() const override { return counters_; }

private:
    ImageSequenceSource(ImageSequence sequence, int imread_flags, cv::Size image_size);

    ImageSequence sequence_;
    int imread_flags_;
    cv::Size image_size_;  ///< every delivered image has this size; others are skipped
    std::size_t next_index_ = 0;
    FrameSourceCounters counters_;
    log::Throttle skip_warnings_{1.0};
};

}  // namespace kuupvo::capture::replay
