#include "daemon/vo_loop.hpp"

#include "daemon/lcm_messages.hpp"

namespace kuupvo::daemon {

namespace {
constexpr const char* kLog = "loop";
}  // namespace

VoLoop::VoLoop(ipc::FrameRingReader& ring, vo::Pipeline& pipeline, FrameBudget& budget, VoLoopSinks sinks, Clock& clock,
               VoLoopOptions options)
    : ring_(ring), pipeline_(pipeline), budget_(budget), sinks_(sinks), clock_(clock), options_(options) {
    // The ring is read from its start, so frames written before the first read count as dropped, not as unseen.
    budget_.start_at(0);
}

void VoLoop::update_capture(const CaptureState& capture) {
    capture_ = capture;
    sinks_.reporter.update_capture(capture);
}

bool VoLoop::process_newest() {
    std::uint64_t skipped = 0;
    const ipc::FrameRingReader::Read read = ring_.read_newest(frame_, &skipped);
    if (read == ipc::FrameRingReader::Read::torn) {
        torn_warnings_.warn(clock_.now().seconds(), kLog,
                            log::str("frame ring: a frame changed while it was copied, or its header did not add up: "
                                     "skipped (",
                                     ring_.torn_reads(), " so far)"));
    }
    if (read != ipc::FrameRingReader::Read::frame) return false;
    const std::uint64_t ring_index = frames_consumed_ + skipped;
    frames_consumed_ = ring_index + 1;
    process(ring_index);
    return true;
}

void VoLoop::process(std::uint64_t ring_index) {
    budget_.take(static_cast<std::int64_t>(ring_index));
    apply_frame_inputs(ring_index);
    const Timestamp started = clock_.now();
    const vo::Odometry& odometry = pipeline_.process(frame_);
    sinks_.trajectory.add(odometry);
    publish(odometry);
    const Timestamp origin =
        options_.latency_origin == LatencyOrigin::capture_time ? frame_.capture_time : frame_.written_time;
    const double latency_ms = seconds_between(clock_.now(), origin) * 1e3;
    sinks_.summary.add_latency_ms(latency_ms);
    if (sinks_.lcm) {
        const Timestamp now = clock_.now();
        if (auto sent = sinks_.lcm->publish_frame_inputs(frame_inputs_message(inputs_, now)); !sent)
            sinks_.reporter.publish_failed(sent.message(), now);
    }

    // With the pose out, the keyframe's bundle adjustment: the frame's work, in its budget and its motion time.
    if (auto refined = pipeline_.refine_map(); !refined)
        refine_warnings_.warn(clock_.now().seconds(), kLog, refined.message());
    budget_.finish(started, clock_.now());
    for (AnnotationWorker* worker : {sinks_.preview, sinks_.annotated_replay})
        if (worker) worker->offer(odometry, frame_.image, clock_.now());
    set_pipeline_load();
    sinks_.summary.add(odometry);
    sinks_.reporter.frame_processed(odometry, pipeline_.last_error(), latency_ms, clock_.now());
}

void VoLoop::apply_frame_inputs(std::uint64_t ring_index) {
    inputs_.sequence = frame_.sequence;
    inputs_.capture_time = frame_.capture_time;
    inputs_.wheels.clear();
    if (const FrameInputs* recorded = recorded_inputs_of(frame_)) {
        inputs_.load_level = recorded->load_level;
        inputs_.max_load_level = recorded->max_load_level;
        inputs_.reset_before = recorded->reset_before;
        inputs_.wheels = recorded->wheels;
        // As live: the pipeline hears of a level when it changes.
        if (inputs_.load_level != applied_load_level_) {
            pipeline_.set_load_level(inputs_.load_level, inputs_.max_load_level);
            applied_load_level_ = inputs_.load_level;
        }
    } else {
        inputs_.load_level = applied_load_level_;
        inputs_.max_load_level = budget_.load_shedding().max_level;
        inputs_.reset_before = capture_.reconnected_at && *capture_.reconnected_at <= ring_index &&
                               reset_for_reconnect_at_ != capture_.reconnected_at;
        if (inputs_.reset_before) {
            log::info(kLog, "the camera came back: restarting tracking (firewall reset)");
            reset_for_reconnect_at_ = capture_.reconnected_at;
        }
        if (options_.wheels) {
            options_.wheels->take_until(frame_.capture_time, inputs_.wheels);
            sinks_.reporter.set_wheel_feed_rejected(options_.wheels->rejected());
        }
    }
    if (inputs_.reset_before) pipeline_.reset();
    for (const WheelOdometrySample& wheel : inputs_.wheels) pipeline_.add_wheel(wheel);
}

const FrameInputs* VoLoop::recorded_inputs_of(const Frame& frame) {
    if (!options_.recorded_inputs) return nullptr;
    const std::vector<FrameInputs>& recorded = *options_.recorded_inputs;
    while (recorded_cursor_ < recorded.size() && recorded[recorded_cursor_].capture_time < frame.capture_time)
        ++recorded_cursor_;
    if (recorded_cursor_ < recorded.size() && recorded[recorded_cursor_].capture_time == frame.capture_time)
        return &recorded[recorded_cursor_++];
    log::warn(kLog, log::str("frame ", frame.sequence, " has no recorded inputs: processed with none"));
    static const FrameInputs kNone;
    return &kNone;
}

void VoLoop::publish(const vo::Odometry& odometry) {
    if (!sinks_.lcm) return;
    const Timestamp now = clock_.now();
    if (auto sent = sinks_.lcm->publish_pose(pose_message(odometry, now)); !sent)
        sinks_.reporter.publish_failed(sent.message(), now);

    if (options_.wheels && odometry.metric && odometry.metric->has_wheel_data) {
        if (auto sent = sinks_.lcm->publish_slip(slip_message(odometry, now, options_.slip_window_s)); !sent)
            sinks_.reporter.publish_failed(sent.message(), now);
    }
}

void VoLoop::set_pipeline_load() {
    if (options_.recorded_inputs) return;  // the recorded levels apply, frame by frame
    const int level = budget_.shedding_level();
    const int max_level = budget_.load_shedding().max_level;
    if (level == applied_load_level_) return;
    pipeline_.set_load_level(level, max_level);
    log::info(kLog, log::str("load shedding level ", level, " of ", max_level));
    applied_load_level_ = level;
}

Status VoLoop::apply(const LoopConfig& loop) {
    if (auto reconfigured = budget_.reconfigure(loop); !reconfigured) return reconfigured;
    set_pipeline_load();
    return {};
}

}  // namespace kuupvo::daemon
