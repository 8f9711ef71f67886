#pragma once
// What kuupvo-dashboard knows of the rover: the newest VO_STATUS, VO_SLIP and VO_PREVIEW, the trajectory from
// VO_POSE seen from above, and the last minutes of health for the plots. The LCM thread writes it, the HTTP
// threads read it, so every call takes the one lock. Its memory is bounded however long it runs: the trajectory
// keeps at most kMaxTrackPoints (halved, every other point, when full) and the plots kHistoryLength statuses.
//
// Time is a parameter (`now`, on the caller's steady clock), so tests drive the ages of the data.
#include <cstdint>
#include <deque>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <kuupvo/pose_t.hpp>
#include <kuupvo/slip_t.hpp>
#include <kuupvo/status_t.hpp>
#include <nlohmann/json.hpp>

#include "common/timestamp.hpp"
#include "ipc/lcm_publisher/bot_core_image.hpp"

namespace kuupvo::dashboard {

/// Trajectory points kept (about 40 min of 20 FPS before the first halving).
inline constexpr std::size_t kMaxTrackPoints = 50'000;
/// Statuses kept for the plots (10 min at VO_STATUS's 1 Hz).
inline constexpr std::size_t kHistoryLength = 600;
/// Data older than this is shown as stale.
inline constexpr double kStaleAfterS = 3.0;

struct TrackPoint {
    double x = 0, z = 0;  ///< camera position in the world frame's ground plane (x right, z forward)
    std::int64_t sequence = 0;
    std::int32_t reset_counter = 0;
};

class DashboardState {
public:
    void add_pose(const kuupvo::pose_t& pose, Timestamp now);
    void add_status(const kuupvo::status_t& status, Timestamp now);
    void add_slip(const kuupvo::slip_t& slip, Timestamp now);
    void add_preview(const bot_core::image_t& image, Timestamp now);

    /// The page's view at `now`: the latest values, each channel's age, the trajectory's summary (its length,
    /// start, current pose, resets; its points come from track_json) and, `with_history`, the plots' history.
    nlohmann::json state_json(Timestamp now, bool with_history) const;
    /// The trajectory points from index `from` on (a page asks for what it has not got yet); `generation` changes
    /// when the points were thinned or restarted, so a page that holds another generation asks again from 0.
    nlohmann::json track_json(std::size_t from) const;
    /// The newest preview's JPEG and its number (0: none yet).
    std::pair<std::uint64_t, std::string> preview_jpeg() const;
    /// A number that grows whenever anything arrives: the event stream sends when it changed.
    std::uint64_t version() const;

private:
    mutable std::mutex mutex_;
    std::uint64_t version_ = 0;
    std::optional<kuupvo::pose_t> pose_;
    std::optional<kuupvo::status_t> status_;
    std::optional<kuupvo::slip_t> slip_;
    std::optional<Timestamp> pose_at_, status_at_, slip_at_, preview_at_;
    std::uint64_t poses_ = 0, previews_ = 0;
    std::vector<TrackPoint> track_;
    std::uint64_t track_generation_ = 0;
    std::vector<TrackPoint> resets_;  ///< where each reset happened (the first pose after it); bounded like track_
    std::int64_t last_sequence_ = -1;
    std::string preview_jpeg_;
    int preview_width_ = 0, preview_height_ = 0;
    std::int64_t preview_utime_ = 0;
    struct HistoryEntry {
        double t_s;  ///< on the dashboard's clock
        std::int32_t inliers;
        float latency_mean_ms, latency_max_ms, total_ms;
        std::int64_t dropped, overruns;
    };
    std::deque<HistoryEntry> history_;
};

}  // namespace kuupvo::dashboard
