#include "daemon/trajectory_recorder.hpp"

namespace kuupvo::daemon {

void TrajectoryRecorder::add(const vo::Odometry& odometry) {
    const vo::OutputPose out = vo::output_pose(odometry);
    if (out.has_pose) {
        with_pose_.poses.push_back(out.T_w_c);
        with_pose_.stamps.push_back(odometry.capture_time);
    }
    // KITTI lines pair with the dataset's frames by index, so every frame before this one that has no line yet
    // (dropped by the loop at realtime pace, or unreadable) repeats the last pose.
    const Pose last = all_.empty() ? Pose() : all_.poses.back();
    while (all_.size() < odometry.sequence) all_.poses.push_back(last);
    all_.poses.push_back(out.has_pose ? out.T_w_c : last);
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
