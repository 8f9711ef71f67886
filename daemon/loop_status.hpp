#pragma once
// The pieces of the loop's status reports (loop_reporter.hpp): the daemon's state, the means over one status
// period, and the one-line summary that VO_STATUS carries and that doubles as the sd_notify STATUS= line.
#include <cstdint>
#include <optional>
#include <string>

#include "capture/frame_source.hpp"
#include "common/timestamp.hpp"
#include "daemon/lcm_messages.hpp"
#include "vo/pipeline.hpp"

namespace kuupvo::daemon {

/// starting until the first frame is processed, camera_lost while a live source has no camera, otherwise the VO's
/// tracking state of the last frame. The loop itself says stopping in its last report.
DaemonState daemon_state(const std::optional<vo::TrackingState>& last_frame, capture::CameraLink link);

/// The frames processed within one status period: the per-stage means VO_STATUS carries and the frame rate.
class StatusPeriod {
public:
    explicit StatusPeriod(Timestamp start) : start_(start) {}
    /// One processed frame's stage times [ms].
    void add(const vo::StageTimes& times);
    /// One processed frame's latency to its pose's publication [ms].
    void add_latency_ms(double ms);
    std::uint64_t frames() const { return frames_; }
    Timestamp start() const { return start_; }
    /// The mean of each stage over the period's frames [ms]; zeros for an empty period.
    vo::StageTimes mean_stage_ms() const;
    /// Mean and largest latency of the period's frames [ms]; 0 for an empty period.
    double mean_latency_ms() const {
        return latency_count_ ? latency_sum_ms_ / static_cast<double>(latency_count_) : 0.0;
    }
    double max_latency_ms() const { return latency_max_ms_; }
    /// Frames processed per second from the period's start to `now`; 0 for an empty period.
    double fps(Timestamp now) const;
    /// A new period from `now` on.
    void restart(Timestamp now);

private:
    Timestamp start_;
    std::uint64_t frames_ = 0;
    vo::StageTimes sum_ms_;
    std::uint64_t latency_count_ = 0;
    double latency_sum_ms_ = 0, latency_max_ms_ = 0;
};

/// "tracking: 9.8 fps; 51 captured = 20 processed + 31 dropped; 20 overruns of 97.1 ms; 231.0 ms/frame, latency
/// 262.5 ms; shedding 0",
/// and once there is a scale "; scale 0.0408 m/unit +-0.9 % fused, metric", with ", held 3.2 s" through a turn or
/// a stop, ", wheels disagree with the camera height" while they do, and "; slipping 52 %" in a slip episode.
std::string status_line(const kuupvo::status_t& status, double fps);

}  // namespace kuupvo::daemon
