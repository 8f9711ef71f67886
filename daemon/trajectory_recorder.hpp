#pragma once
// The estimated camera trajectory of a run, kept frame by frame for the --trajectory file, and written to it as
// the poses come: each frame's line is appended and flushed when the frame is added, so a run that ends abnormally
// (SIGKILL, a crash) leaves a file of every frame processed before, which kuupvo-eval and evo read; it is synced to
// the disk every kSyncEveryLines lines, so a power loss costs at most about a second of frames.
#include <cstddef>
#include <string>

#include "common/result.hpp"
#include "common/trajectory/trajectory_io.hpp"
#include "vo/pipeline.hpp"

namespace kuupvo::daemon {

/// The estimated camera trajectory T_w_c, from the processed frames in the order they were processed.
class TrajectoryRecorder {
public:
    TrajectoryRecorder() = default;
    ~TrajectoryRecorder();
    TrajectoryRecorder(TrajectoryRecorder&& other) noexcept;
    TrajectoryRecorder& operator=(TrajectoryRecorder&&) = delete;
    TrajectoryRecorder(const TrajectoryRecorder&) = delete;
    TrajectoryRecorder& operator=(const TrajectoryRecorder&) = delete;

    /// From now on every frame's lines go to `file` as the frame is added; what was in `file` is gone at once, so
    /// a file of an earlier run is never taken for this one's.
    Status stream_to(const std::string& file, TrajectoryFormat format);
    /// Syncs and closes the stream. An error when a write of the stream failed (a full disk): write() then gives
    /// the whole file again from memory. A file that got no pose line is removed, as it would parse as no
    /// trajectory.
    Status finish_stream();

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
    /// Lines between two syncs of the stream to the disk: about a second at the camera's rate.
    static constexpr std::size_t kSyncEveryLines = 20;
    void append(const std::string& text);
    void close_stream();

    Trajectory with_pose_;  ///< frames that have a pose, stamped
    Trajectory all_;        ///< every source frame by sequence, unstamped, the last pose carried over where none

    int fd_ = -1;  ///< the stream's file, or -1
    std::string stream_file_;
    TrajectoryFormat stream_format_ = TrajectoryFormat::tum;
    std::size_t lines_since_sync_ = 0;
    std::string stream_error_;  ///< the first failed write, empty while none
};

}  // namespace kuupvo::daemon
