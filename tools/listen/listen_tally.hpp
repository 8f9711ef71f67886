#pragma once
// What kuupvo-listen heard from kuupvod, and whether the daemon's numbers agree: every status has
// captured = processed + dropped, pose sequences rise, and once the last status (state stopping) came, there was one
// pose per processed frame.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <kuupvo/pose_t.hpp>
#include <kuupvo/status_t.hpp>
#include "common/pose.hpp"

namespace kuupvo::listen {

class ListenTally {
public:
    void add(const kuupvo::pose_t& pose);
    void add(const kuupvo::status_t& status);

    std::uint64_t poses() const { return poses_; }
    std::uint64_t statuses() const { return statuses_; }
    const std::optional<kuupvo::status_t>& last_status() const { return last_status_; }
    /// The daemon's last status (state stopping) has arrived.
    bool stopping_seen() const;

    /// What does not add up; empty when everything does.
    std::vector<std::string> disagreements() const;
    /// A few lines: the counts, the last status, the disagreements.
    std::string report() const;

private:
    std::uint64_t poses_ = 0;
    std::uint64_t statuses_ = 0;
    std::optional<std::int64_t> first_sequence_, last_sequence_;
    std::uint64_t sequences_not_rising_ = 0;
    std::uint64_t statuses_not_adding_up_ = 0;
    std::optional<kuupvo::status_t> last_status_;
};

/// One line for a status message, as kuupvo-listen prints it.
std::string status_text(const kuupvo::status_t& status);
/// One line for a pose message.
std::string pose_text(const kuupvo::pose_t& pose);
/// The message's T_w_c (camera -> world).
Pose T_w_c_of(const kuupvo::pose_t& pose);

}  // namespace kuupvo::listen
