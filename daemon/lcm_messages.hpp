#pragma once
// The one conversion from the pipeline's result to kuupvod's LCM messages (ipc/lcm/*.lcm): a frame's vo::Odometry
// to kuupvo.pose_t and, with wheel odometry, kuupvo.slip_t; the scale stage's state into kuupvo.status_t.
#include <cstdint>
#include <optional>

#include <kuupvo/pose_t.hpp>
#include <kuupvo/slip_t.hpp>
#include <kuupvo/status_t.hpp>

#include "common/timestamp.hpp"
#include "vo/pipeline.hpp"

namespace kuupvo::daemon {

/// The frame's pose as it goes out (vo::output_pose: metric with the scale stage, withheld while it awaits its
/// first measurement), with its state, reset counter and support.
kuupvo::pose_t pose_message(const vo::Odometry& odometry, Timestamp publish_time);

/// The frame's slip; `window_s` is vo.scale.slip.window_s. Only meaningful with odometry.metric.
kuupvo::slip_t slip_message(const vo::Odometry& odometry, Timestamp publish_time, double window_s);

/// The scale and slip fields of a status message, from the last frame's scale stage; without one (vo.scale off, or
/// no frame yet) 1 m per VO unit, unknown sigma, no source.
void set_scale_fields(const std::optional<vo::MetricOdometry>& metric, kuupvo::status_t& message);

/// kuupvo.status_t's STATE_ values.
enum class DaemonState : std::int8_t {
    starting = kuupvo::status_t::STATE_STARTING,
    initialising = kuupvo::status_t::STATE_INITIALISING,
    tracking = kuupvo::status_t::STATE_TRACKING,
    lost = kuupvo::status_t::STATE_LOST,
    camera_lost = kuupvo::status_t::STATE_CAMERA_LOST,
    stopping = kuupvo::status_t::STATE_STOPPING,
    orientation_only = kuupvo::status_t::STATE_ORIENTATION_ONLY,
};

}  // namespace kuupvo::daemon
