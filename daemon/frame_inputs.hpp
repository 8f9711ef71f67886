#pragma once
// What the VO loop hands the pipeline for one frame besides its image: the load level, a reset, the wheel readings.
// They depend on timing live (how busy the loop was, when LCM messages arrived), so the loop publishes them per frame
// (kuupvo.frame_inputs_t, ipc/lcm/frame_inputs_t.lcm) and `kuupvod --replay DIR --as-recorded` hands the pipeline
// the same ones again, from the recording's LCM log, for the live poses bit for bit.
//
//   auto recorded = RecordedFrameInputs::read("DIR/vo.lcmlog", "VO_FRAME_INPUTS");
//   auto source = AsRecordedSource::create(std::move(replay_source), *recorded);  // the frames the daemon processed
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <kuupvo/frame_inputs_t.hpp>

#include "capture/frame_source.hpp"
#include "common/result.hpp"
#include "common/wheel_odometry.hpp"

namespace kuupvo::daemon {

/// What kuupvo-record writes beside the replay layout (image_0/, times.txt, camera.json, wheel_odometry.txt): the
/// LCM log of the daemon's messages and its effective config.
inline constexpr const char* kRecordingLcmLog = "vo.lcmlog";
inline constexpr const char* kRecordingConfig = "kuupvod.json";

struct FrameInputs {
    std::uint64_t sequence = 0;  ///< the frame's Frame::sequence
    Timestamp capture_time;      ///< the frame's Frame::capture_time
    int load_level = 0;          ///< the pipeline's load level (vo::Pipeline::set_load_level) for this frame
    int max_load_level = 0;      ///< loop.load_shedding.max_level then
    bool reset_before = false;   ///< vo::Pipeline::reset() just before this frame
    std::vector<WheelOdometrySample> wheels;  ///< handed to vo::Pipeline::add_wheel just before this frame
};

kuupvo::frame_inputs_t frame_inputs_message(const FrameInputs& inputs, Timestamp publish_time);
/// Fails when the message's arrays disagree with its count.
Result<FrameInputs> frame_inputs_from(const kuupvo::frame_inputs_t& message);

/// The frame inputs of a recording's LCM log, in the order the daemon processed the frames.
class RecordedFrameInputs {
public:
    /// Fails when the log cannot be read or holds no message on `channel`.
    static Result<RecordedFrameInputs> read(const std::string& lcm_log, const std::string& channel);

    const std::vector<FrameInputs>& frames() const { return frames_; }

private:
    std::vector<FrameInputs> frames_;
};

/// A recording's frames, only those the live daemon processed (in their order) and with the sequence numbers and
/// capture times they had live: it wraps the recording's replay source and leaves out the frames the live loop
/// dropped. A processed frame the recorder missed cannot be given; such frames are counted and named.
class AsRecordedSource final : public capture::FrameSource {
public:
    AsRecordedSource(std::unique_ptr<capture::FrameSource> recording, std::vector<FrameInputs> processed);

    Result<capture::NextFrame> next(Frame& frame) override;
    const std::string& name() const override { return name_; }
    std::optional<CameraCalibration> calibration() const override { return recording_->calibration(); }
    std::optional<std::size_t> frame_count() const override { return processed_.size(); }
    std::optional<double> nominal_fps() const override { return recording_->nominal_fps(); }
    capture::FrameSourceCounters counters() const override;

    /// Frames the live daemon processed that the recording does not hold.
    std::uint64_t missing() const { return missing_; }

private:
    std::unique_ptr<capture::FrameSource> recording_;
    std::vector<FrameInputs> processed_;
    std::string name_;
    std::size_t next_ = 0;
    std::uint64_t missing_ = 0;
    std::uint64_t delivered_ = 0;
    bool have_pending_ = false;  ///< `pending_` holds a recorded frame read ahead and not matched yet
    Frame pending_;
};

}  // namespace kuupvo::daemon
