#include "daemon/frame_inputs.hpp"

#include <cstdlib>

#include <lcm/lcm-cpp.hpp>

#include "common/log.hpp"

namespace kuupvo::daemon {

namespace {
constexpr const char* kLog = "as-recorded";
/// times.txt holds seconds with 9 decimals, which read back within a nanosecond; the live stamp is then put back.
constexpr std::int64_t kSameFrameNs = 500;
}  // namespace

kuupvo::frame_inputs_t frame_inputs_message(const FrameInputs& inputs, Timestamp publish_time) {
    kuupvo::frame_inputs_t message{};
    message.publish_time_us = publish_time.microseconds();
    message.frame_sequence = static_cast<std::int64_t>(inputs.sequence);
    message.capture_time_ns = inputs.capture_time.ns;
    message.load_level = inputs.load_level;
    message.max_load_level = inputs.max_load_level;
    message.reset_before = inputs.reset_before;
    message.wheel_count = static_cast<std::int32_t>(inputs.wheels.size());
    message.wheel_time_ns.reserve(inputs.wheels.size());
    message.wheel_distance_m.reserve(inputs.wheels.size());
    for (const WheelOdometrySample& wheel : inputs.wheels) {
        message.wheel_time_ns.push_back(wheel.time.ns);
        message.wheel_distance_m.push_back(wheel.distance_m);
    }
    return message;
}

Result<FrameInputs> frame_inputs_from(const kuupvo::frame_inputs_t& message) {
    const auto count = static_cast<std::size_t>(message.wheel_count);
    if (message.wheel_count < 0 || message.wheel_time_ns.size() != count || message.wheel_distance_m.size() != count)
        return make_error(log::str("frame ", message.frame_sequence, ": wheel_count ", message.wheel_count,
                                   " does not match its arrays"));
    FrameInputs inputs;
    inputs.sequence = static_cast<std::uint64_t>(message.frame_sequence);
    inputs.capture_time = Timestamp{message.capture_time_ns};
    inputs.load_level = message.load_level;
    inputs.max_load_level = message.max_load_level;
    inputs.reset_before = message.reset_before;
    for (std::size_t i = 0; i < count; ++i)
        inputs.wheels.push_back({Timestamp{message.wheel_time_ns[i]}, message.wheel_distance_m[i]});
    return inputs;
}

Result<RecordedFrameInputs> RecordedFrameInputs::read(const std::string& lcm_log, const std::string& channel) {
    lcm::LogFile log(lcm_log, "r");
    if (!log.good()) return make_error(lcm_log + ": cannot read this LCM log");
    RecordedFrameInputs recorded;
    std::uint64_t undecodable = 0;
    while (const lcm::LogEvent* event = log.readNextEvent()) {
        if (event->channel != channel) continue;
        kuupvo::frame_inputs_t message;
        if (message.decode(event->data, 0, event->datalen) != event->datalen) {
            ++undecodable;
            continue;
        }
        auto inputs = frame_inputs_from(message);
        if (!inputs) return make_error(lcm_log + ": " + inputs.message());
        recorded.frames_.push_back(std::move(*inputs));
    }
    if (undecodable > 0) log::warn(kLog, log::str(lcm_log, ": ", undecodable, " ", channel, " messages do not decode"));
    if (recorded.frames_.empty()) {
        return make_error(lcm_log + " holds no " + channel +
                          " message: the recording cannot say which frames the daemon processed and with which "
                          "inputs (was it made from a kuupvod with LCM on?)");
    }
    return recorded;
}

AsRecordedSource::AsRecordedSource(std::unique_ptr<capture::FrameSource> recording, std::vector<FrameInputs> processed)
    : recording_(std::move(recording)), processed_(std::move(processed)), name_("as-recorded:" + recording_->name()) {}

Result<capture::NextFrame> AsRecordedSource::next(Frame& frame) {
    while (next_ < processed_.size()) {
        const FrameInputs& wanted = processed_[next_];
        if (!have_pending_) {
            auto read = recording_->next(pending_);
            if (!read) return read.error();
            if (*read == capture::NextFrame::no_frame_yet) return read;
            if (*read == capture::NextFrame::end_of_stream) break;
            have_pending_ = true;
        }
        const std::int64_t ahead_ns = pending_.capture_time.ns - wanted.capture_time.ns;
        if (ahead_ns < -kSameFrameNs) {  // a frame the live loop dropped
            have_pending_ = false;
            continue;
        }
        if (ahead_ns > kSameFrameNs) {  // the recorder missed this processed frame
            if (missing_ == 0) {
                log::warn(kLog, log::str("frame ", wanted.sequence,
                                         ", processed live, is not in the recording: the poses from here on are not "
                                         "the live ones"));
            }
            ++missing_;
            ++next_;
            continue;
        }
        have_pending_ = false;
        std::swap(frame, pending_);
        frame.sequence = wanted.sequence;
        frame.capture_time = wanted.capture_time;
        ++next_;
        ++delivered_;
        return capture::NextFrame::frame;
    }
    if (next_ < processed_.size()) {
        log::warn(kLog, log::str("the recording ends before ", processed_.size() - next_,
                                 " of the frames processed live (from frame ", processed_[next_].sequence, " on)"));
        missing_ += processed_.size() - next_;
        next_ = processed_.size();
    }
    return capture::NextFrame::end_of_stream;
}

capture::FrameSourceCounters AsRecordedSource::counters() const {
    capture::FrameSourceCounters counters = recording_->counters();
    counters.frames_delivered = delivered_;
    counters.frames_dropped = missing_;
    return counters;
}

}  // namespace kuupvo::daemon
