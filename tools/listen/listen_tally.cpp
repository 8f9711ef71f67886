#include "tools/listen/listen_tally.hpp"

#include <cstdio>
#include <sstream>

namespace kuupvo::listen {

namespace {
const char* tracking_name(std::int8_t state) {
    switch (state) {
        case kuupvo::pose_t::STATE_INITIALISING: return "initialising";
        case kuupvo::pose_t::STATE_TRACKING: return "tracking";
        case kuupvo::pose_t::STATE_LOST: return "lost";
        case kuupvo::pose_t::STATE_ORIENTATION_ONLY: return "orientation_only";
        default: return "unknown";
    }
}
}  // namespace

void ListenTally::add(const kuupvo::pose_t& pose) {
    if (last_sequence_ && pose.frame_sequence <= *last_sequence_) ++sequences_not_rising_;
    if (!first_sequence_) first_sequence_ = pose.frame_sequence;
    last_sequence_ = pose.frame_sequence;
    ++poses_;
}

void ListenTally::add(const kuupvo::status_t& status) {
    if (status.frames_captured != status.frames_processed + status.frames_dropped) ++statuses_not_adding_up_;
    last_status_ = status;
    ++statuses_;
}

bool ListenTally::stopping_seen() const {
    return last_status_ && last_status_->state == kuupvo::status_t::STATE_STOPPING;
}

std::vector<std::string> ListenTally::disagreements() const {
    std::vector<std::string> out;
    if (statuses_not_adding_up_ > 0)
        out.push_back(std::to_string(statuses_not_adding_up_) +
                      " status messages where captured != processed + dropped");
    if (sequences_not_rising_ > 0)
        out.push_back(std::to_string(sequences_not_rising_) + " poses whose frame_sequence did not rise");
    if (stopping_seen() && static_cast<std::int64_t>(poses_) != last_status_->frames_processed) {
        out.push_back(std::to_string(poses_) + " poses received, but the last status says " +
                      std::to_string(last_status_->frames_processed) + " frames were processed");
    }
    return out;
}

std::string ListenTally::report() const {
    std::ostringstream out;
    out << "kuupvo-listen: " << poses_ << " poses";
    if (first_sequence_) out << " (frames " << *first_sequence_ << " to " << *last_sequence_ << ")";
    out << ", " << statuses_ << " status messages\n";
    if (last_status_) out << "  last status: " << status_text(*last_status_) << "\n";
    const auto problems = disagreements();
    if (problems.empty()) {
        out << "  the counts add up" << (stopping_seen() ? ", one pose per processed frame" : "") << "\n";
    }
    for (const auto& problem : problems) out << "  DISAGREES: " << problem << "\n";
    return out.str();
}

std::string status_text(const kuupvo::status_t& status) {
    char line[160];
    std::snprintf(line, sizeof line, " (cpu %.0f %%, rss %.0f MB, latency up to %.1f ms)",
                  static_cast<double>(status.cpu_percent), static_cast<double>(status.rss_bytes) / 1e6,
                  static_cast<double>(status.latency_max_ms));
    return status.message + line;
}

Pose T_w_c_of(const kuupvo::pose_t& pose) {
    const Eigen::Quaterniond q(pose.orientation[0], pose.orientation[1], pose.orientation[2], pose.orientation[3]);
    return Pose(q.normalized(), Eigen::Vector3d(pose.position[0], pose.position[1], pose.position[2]));
}

std::string pose_text(const kuupvo::pose_t& pose) {
    char line[200];
    std::snprintf(line, sizeof line, "frame %lld %s: position %.3f %.3f %.3f, %d inliers, quality %.2f, %d resets%s",
                  static_cast<long long>(pose.frame_sequence), tracking_name(pose.tracking_state), pose.position[0],
                  pose.position[1], pose.position[2], pose.inlier_count, static_cast<double>(pose.quality),
                  pose.reset_counter, pose.is_keyframe ? ", keyframe" : "");
    return line;
}

}  // namespace kuupvo::listen
