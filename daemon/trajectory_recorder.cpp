#include "daemon/trajectory_recorder.hpp"

#include <cerrno>
#include <cstring>
#include <utility>

#include <fcntl.h>
#include <unistd.h>

#include "common/log.hpp"

namespace kuupvo::daemon {

TrajectoryRecorder::~TrajectoryRecorder() { close_stream(); }

TrajectoryRecorder::TrajectoryRecorder(TrajectoryRecorder&& other) noexcept
    : with_pose_(std::move(other.with_pose_)),
      all_(std::move(other.all_)),
      fd_(std::exchange(other.fd_, -1)),
      stream_file_(std::move(other.stream_file_)),
      stream_format_(other.stream_format_),
      lines_since_sync_(other.lines_since_sync_),
      stream_error_(std::move(other.stream_error_)) {}

Status TrajectoryRecorder::stream_to(const std::string& file, TrajectoryFormat format) {
    close_stream();
    fd_ = ::open(file.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd_ < 0) return make_error("cannot write " + file + ": " + std::strerror(errno));
    stream_file_ = file;
    stream_format_ = format;
    stream_error_.clear();
    append(std::string(trajectory_header(format)));
    return {};
}

void TrajectoryRecorder::append(const std::string& text) {
    if (fd_ < 0 || !stream_error_.empty() || text.empty()) return;
    std::size_t done = 0;
    while (done < text.size()) {
        const ssize_t n = ::write(fd_, text.data() + done, text.size() - done);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) {
            stream_error_ = stream_file_ + ": write failed: " + std::strerror(errno);
            log::error("kuupvod", stream_error_ + " (the trajectory is kept in memory and written again at the end)");
            return;
        }
        done += static_cast<std::size_t>(n);
    }
    if (++lines_since_sync_ >= kSyncEveryLines) {
        ::fdatasync(fd_);
        lines_since_sync_ = 0;
    }
}

void TrajectoryRecorder::close_stream() {
    if (fd_ < 0) return;
    ::fdatasync(fd_);
    ::close(fd_);
    fd_ = -1;
}

Status TrajectoryRecorder::finish_stream() {
    if (fd_ < 0) return {};
    close_stream();
    if (lines(stream_format_) == 0) {
        ::unlink(stream_file_.c_str());
        return {};
    }
    if (!stream_error_.empty()) return make_error(stream_error_);
    return {};
}

void TrajectoryRecorder::add(const vo::Odometry& odometry) {
    const vo::OutputPose out = vo::output_pose(odometry);
    std::string text;
    if (out.has_pose) {
        with_pose_.poses.push_back(out.T_w_c);
        with_pose_.stamps.push_back(odometry.capture_time);
        if (fd_ >= 0 && stream_format_ != TrajectoryFormat::kitti)
            text = trajectory_line(stream_format_, odometry.capture_time, out.T_w_c);
    }
    // KITTI lines pair with the dataset's frames by index, so every frame before this one that has no line yet
    // (dropped by the loop at realtime pace, or unreadable) repeats the last pose.
    const Pose last = all_.empty() ? Pose() : all_.poses.back();
    const bool kitti = stream_format_ == TrajectoryFormat::kitti && fd_ >= 0;
    while (all_.size() < odometry.sequence) {
        all_.poses.push_back(last);
        if (kitti) text += trajectory_line(TrajectoryFormat::kitti, Timestamp{}, last);
    }
    all_.poses.push_back(out.has_pose ? out.T_w_c : last);
    if (kitti) text += trajectory_line(TrajectoryFormat::kitti, Timestamp{}, all_.poses.back());
    append(text);
}

Status TrajectoryRecorder::write(const std::string& file, TrajectoryFormat format) const {
    switch (format) {
        case TrajectoryFormat::tum: return write_tum(file, with_pose_);
        case TrajectoryFormat::kitti: return write_kitti(file, all_);
        case TrajectoryFormat::euroc: return write_euroc_csv(file, with_pose_);
    }
    return make_error("unknown trajectory format");
}

}  // namespace kuupvo::daemon
