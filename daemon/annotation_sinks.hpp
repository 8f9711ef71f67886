#pragma once
// Where annotated frames (daemon/annotation_worker.hpp) go: the preview on LCM as a JPEG in libbot's
// bot_core.image_t, and an annotated replay as a video file or a folder of PNGs.
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include "ipc/lcm_publisher/bot_core_image.hpp"

#include "common/result.hpp"
#include "common/timestamp.hpp"
#include "daemon/annotation_worker.hpp"
#include "daemon/preview_config.hpp"
#include "ipc/lcm_publisher/lcm_publisher.hpp"

namespace kuupvo::daemon {

/// A JPEG of `annotated` (8-bit BGR) as bot_core.image_t (PIXEL_FORMAT_MJPEG), utime the frame's capture time.
Result<bot_core::image_t> preview_message(const cv::Mat& annotated, Timestamp capture_time, int jpeg_quality);

/// Publishes each annotated frame on `config.channel`; `lcm` must outlive the sink.
AnnotationWorker::Sink lcm_preview_sink(ipc::LcmPublisher& lcm, const PreviewConfig& config);

/// `out` ending in .mp4, .avi or .mkv: a video at `fps` (MPEG-4 part 2 in .mp4 and .mkv, Motion JPEG in .avi),
/// opened with the first frame's size; anything else: a folder (made when absent, and then empty or absent)
/// that gets one PNG per frame, named by the frame's sequence (frame_000042.png). Fails at once when the folder
/// cannot be made or holds files, or when a video's folder does not exist.
Result<AnnotationWorker::Sink> annotated_replay_sink(const std::string& out, double fps);

}  // namespace kuupvo::daemon
