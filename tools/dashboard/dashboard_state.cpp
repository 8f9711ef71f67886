#include "tools/dashboard/dashboard_state.hpp"

#include <cmath>

namespace kuupvo::dashboard {

namespace {
const char* pose_state_name(std::int8_t state) {
    switch (state) {
        case kuupvo::pose_t::STATE_INITIALISING: return "initialising";
        case kuupvo::pose_t::STATE_TRACKING: return "tracking";
        case kuupvo::pose_t::STATE_LOST: return "lost";
    }
    return "unknown";
}

const char* daemon_state_name(std::int8_t state) {
    switch (state) {
        case kuupvo::status_t::STATE_STARTING: return "starting";
        case kuupvo::status_t::STATE_INITIALISING: return "initialising";
        case kuupvo::status_t::STATE_TRACKING: return "tracking";
        case kuupvo::status_t::STATE_LOST: return "lost";
        case kuupvo::status_t::STATE_CAMERA_LOST: return "camera lost";
        case kuupvo::status_t::STATE_STOPPING: return "stopped";
    }
    return "unknown";
}

const char* scale_source_name(std::int8_t source) {
    switch (source) {
        case kuupvo::status_t::SCALE_SOURCE_CAMERA_HEIGHT: return "camera height";
        case kuupvo::status_t::SCALE_SOURCE_WHEELS: return "wheels";
        case kuupvo::status_t::SCALE_SOURCE_FUSED: return "fused";
    }
    return "none";
}

nlohmann::json age_of(const std::optional<Timestamp>& at, Timestamp now) {
    if (!at) return nullptr;
    return seconds_between(now, *at);
}

/// JSON has no infinity: an unknown sigma (1e30 on LCM) is null.
nlohmann::json finite_or_null(double value) {
    if (!std::isfinite(value) || std::abs(value) >= 1e29) return nullptr;
    return value;
}

/// Every other point, the newest kept: the shape of a long drive stays, its memory halves.
void thin(std::vector<TrackPoint>& points) {
    std::vector<TrackPoint> kept;
    kept.reserve(points.size() / 2 + 1);
    for (std::size_t i = points.size() % 2 == 0 ? 1 : 0; i < points.size(); i += 2) kept.push_back(points[i]);
    points.swap(kept);
}
}  // namespace

void DashboardState::add_pose(const kuupvo::pose_t& pose, Timestamp now) {
    std::lock_guard lock(mutex_);
    ++version_;
    ++poses_;
    pose_at_ = now;
    // A sequence that runs backwards is a restarted kuupvod: its world starts anew.
    if (pose.frame_sequence <= last_sequence_) {
        track_.clear();
        resets_.clear();
        ++track_generation_;
    }
    last_sequence_ = pose.frame_sequence;
    const bool has_position = pose.tracking_state != kuupvo::pose_t::STATE_INITIALISING;
    if (has_position) {
        const TrackPoint point{pose.position[0], pose.position[2], pose.frame_sequence, pose.reset_counter};
        if (!track_.empty() && pose.reset_counter != track_.back().reset_counter) {
            resets_.push_back(point);
            if (resets_.size() > kMaxTrackPoints) resets_.erase(resets_.begin());
        }
        track_.push_back(point);
        if (track_.size() > kMaxTrackPoints) {
            thin(track_);
            ++track_generation_;
        }
    }
    pose_ = pose;
}

void DashboardState::add_status(const kuupvo::status_t& status, Timestamp now) {
    std::lock_guard lock(mutex_);
    ++version_;
    status_ = status;
    status_at_ = now;
    history_.push_back({now.seconds(), status.inlier_count, status.latency_mean_ms, status.latency_max_ms,
                        status.total_ms, status.frames_dropped, status.overruns});
    if (history_.size() > kHistoryLength) history_.pop_front();
}

void DashboardState::add_slip(const kuupvo::slip_t& slip, Timestamp now) {
    std::lock_guard lock(mutex_);
    ++version_;
    slip_ = slip;
    slip_at_ = now;
}

void DashboardState::add_preview(const bot_core::image_t& image, Timestamp now) {
    // Only JPEG is shown (what kuupvod sends); another format's bytes would not display.
    if (image.pixelformat != bot_core::image_t::PIXEL_FORMAT_MJPEG) return;
    std::lock_guard lock(mutex_);
    ++version_;
    ++previews_;
    preview_at_ = now;
    preview_jpeg_.assign(image.data.begin(), image.data.end());
    preview_width_ = image.width;
    preview_height_ = image.height;
    preview_utime_ = image.utime;
}

std::uint64_t DashboardState::version() const {
    std::lock_guard lock(mutex_);
    return version_;
}

std::pair<std::uint64_t, std::string> DashboardState::preview_jpeg() const {
    std::lock_guard lock(mutex_);
    return {previews_, preview_jpeg_};
}

nlohmann::json DashboardState::track_json(std::size_t from) const {
    std::lock_guard lock(mutex_);
    nlohmann::json points = nlohmann::json::array();
    for (std::size_t i = from; i < track_.size(); ++i) points.push_back({track_[i].x, track_[i].z});
    return {{"generation", track_generation_}, {"from", from}, {"size", track_.size()}, {"points", points}};
}

nlohmann::json DashboardState::state_json(Timestamp now, bool with_history) const {
    std::lock_guard lock(mutex_);
    nlohmann::json j;
    j["version"] = version_;
    j["stale_after_s"] = kStaleAfterS;
    j["age_s"] = {{"pose", age_of(pose_at_, now)},
                  {"status", age_of(status_at_, now)},
                  {"slip", age_of(slip_at_, now)},
                  {"preview", age_of(preview_at_, now)}};
    j["poses"] = poses_;
    if (pose_) {
        const kuupvo::pose_t& p = *pose_;
        j["pose"] = {{"sequence", p.frame_sequence},
                     {"state", pose_state_name(p.tracking_state)},
                     {"position", {p.position[0], p.position[1], p.position[2]}},
                     {"scale_is_metric", p.scale_is_metric},
                     {"reset_counter", p.reset_counter},
                     {"inliers", p.inlier_count},
                     {"quality", p.quality}};
    }
    nlohmann::json track = {{"generation", track_generation_}, {"size", track_.size()}};
    if (!track_.empty()) {
        track["start"] = {track_.front().x, track_.front().z};
        track["current"] = {track_.back().x, track_.back().z};
    }
    nlohmann::json resets = nlohmann::json::array();
    for (const TrackPoint& r : resets_) resets.push_back({r.x, r.z});
    track["resets"] = resets;
    j["track"] = track;
    if (status_) {
        const kuupvo::status_t& s = *status_;
        j["status"] = {{"state", daemon_state_name(s.state)},
                       {"message", s.message},
                       {"captured", s.frames_captured},
                       {"processed", s.frames_processed},
                       {"dropped", s.frames_dropped},
                       {"overruns", s.overruns},
                       {"budget_ms", s.loop_budget_ms},
                       {"total_ms", s.total_ms},
                       {"features", s.feature_count},
                       {"inliers", s.inlier_count},
                       {"keyframes", s.keyframes},
                       {"last_keyframe_rule", s.last_keyframe_rule},
                       {"load_shedding_level", s.load_shedding_level},
                       {"cpu_percent", s.cpu_percent},
                       {"rss_bytes", s.rss_bytes},
                       {"latency_mean_ms", s.latency_mean_ms},
                       {"latency_max_ms", s.latency_max_ms},
                       {"scale_is_metric", s.scale_is_metric},
                       {"metres_per_vo_unit", s.metres_per_vo_unit},
                       {"scale_relative_sigma", finite_or_null(s.scale_relative_sigma)},
                       {"scale_source", scale_source_name(s.scale_source)},
                       {"scale_held_s", s.scale_held_s},
                       {"previews_published", s.previews_published},
                       {"previews_dropped", s.previews_dropped}};
    }
    if (slip_) {
        j["slip"] = {{"known", slip_->known},
                     {"ratio", slip_->slip_ratio},
                     {"slipping", slip_->slipping},
                     {"wheel_distance_m", slip_->wheel_distance_m},
                     {"visual_distance_m", slip_->visual_distance_m}};
    } else if (status_) {
        j["slip"] = {{"known", status_->slip_known}, {"ratio", status_->slip_ratio}, {"slipping", status_->slipping}};
    }
    j["preview"] = {
        {"number", previews_}, {"width", preview_width_}, {"height", preview_height_}, {"utime", preview_utime_}};
    if (!with_history) return j;
    nlohmann::json history = nlohmann::json::array();
    for (const HistoryEntry& h : history_)
        history.push_back({{"t", h.t_s - now.seconds()},
                           {"inliers", h.inliers},
                           {"latency_mean_ms", h.latency_mean_ms},
                           {"latency_max_ms", h.latency_max_ms},
                           {"total_ms", h.total_ms},
                           {"dropped", h.dropped},
                           {"overruns", h.overruns}});
    j["history"] = history;
    return j;
}

}  // namespace kuupvo::dashboard
