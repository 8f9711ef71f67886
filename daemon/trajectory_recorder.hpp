#pragma once
// The estimated camera trajectory of a run, kept frame by frame for the --trajectory file.
#include <string>

#include "common/result.hpp"
#include "common/trajectory/trajectory_io.hpp"
#include "vo/pipeline.hpp"

namespace kuupvo::daemon {

/// The estimated camera trajectory T_w_c, from the processed frames in the order they were processed.
class TrajectoryRecorder {
public:
    void add(const vo::Odometry& odometry);
    /// TUM and EuRoC: the frames with a pose, stamped. KITTI: one line per frame of the source up to the last one
    /// processed (Frame::sequence), so lines pair with the dataset's frames by index; a frame without a pose, or
    /// one the loop dropped, repeats the last pose (the identity before initialisation).
    Status write(const std::string& file, TrajectoryFormat format) const;
    /// Lines a KITTI file gets.
    std::size_t frames() const { return all_.size(); }
    std::size_t frames_with_pose() const { return with_pose_.size(); }
    /// Lines a file of this format gets.
    std::size_t lines(TrajectoryFormat format) const {
        return format == TrajectoryFormat::kitti ? frames() : frames_with_pose();
    }

private:
    Trajectory with_pose_;  ///< frames that have a pose, stamped
    Trajectory all_;        ///< every source frame by sequence, unstamped, the last pose carried over where none
};

}  // namespace kuupvo::daemon
