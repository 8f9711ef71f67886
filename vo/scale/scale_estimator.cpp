#include "vo/scale/scale_estimator.hpp"

#include <algorithm>
#include <cmath>

#include "common/log.hpp"
#include "vo/motion/bearing_geometry.hpp"

namespace kuupvo::vo {

namespace {
constexpr const char* kLog = "scale";
/// Keyframes kept for wheel pairs: far more than any pair spans at min_distance_m.
constexpr std::size_t kMaxKeyframeRecords = 200;

template <class T>
void keep_newest(std::deque<T>& values, std::size_t count) {
    while (values.size() > count) values.pop_front();
}
}  // namespace

std::string_view scale_source_name(ScaleSource source) {
    switch (source) {
        case ScaleSource::none: return "none";
        case ScaleSource::camera_height: return "camera_height";
        case ScaleSource::wheels: return "wheels";
        case ScaleSource::fused: return "fused";
    }
    return "unknown";
}

ScaleEstimator::ScaleEstimator(const ScaleConfig& config)
    : config_(config),
      ground_(config.height, config.camera_pitch_down_deg),
      wheels_(config.wheels),
      slip_(config.slip) {}

bool ScaleEstimator::add_wheel(const WheelOdometrySample& sample) {
    const WheelReading reading = wheels_.add(sample);
    out_.wheel_readings_rejected = wheels_.rejected();
    return reading == WheelReading::taken || reading == WheelReading::restarted;
}

void ScaleEstimator::start_over() {
    // A firewall reset starts a new map whose unit is only roughly the old one (the VO takes it from the recent
    // speed): its measurements start afresh, and the last scale holds meanwhile with a doubled uncertainty.
    ground_heights_.clear();
    wheel_scales_.clear();
    keyframes_.clear();
    slip_.restart();
    slip_since_keyframe_ = false;
    relative_sigma_ *= 2;
}

void ScaleEstimator::measure_wheels(const KeyframeRecord& newest) {
    if (!newest.wheel_m) return;
    // The newest earlier keyframe at least min_distance_m back by the wheels, unless the rover turned or slipped
    // on the way there.
    bool slipped = newest.slip_since_previous;
    const double max_rotation = deg_to_rad(config_.wheels.max_rotation_deg);
    for (auto it = keyframes_.rbegin(); it != keyframes_.rend(); ++it) {
        if (!it->wheel_m || it->wheel_epoch != newest.wheel_epoch) return;
        if ((it->T_w_c.inverse() * newest.T_w_c).rotation_angle() > max_rotation) return;
        const double wheel_m = *newest.wheel_m - *it->wheel_m;
        if (wheel_m >= config_.wheels.min_distance_m) {
            const double vo_distance = (newest.T_w_c.translation() - it->T_w_c.translation()).norm();
            if (!slipped && vo_distance > 0) wheel_scales_.push_back({newest.time, wheel_m / vo_distance});
            return;
        }
        slipped = slipped || it->slip_since_previous;
    }
}

void ScaleEstimator::measure_at_keyframe(const Odometry& odometry) {
    KeyframeRecord record{odometry.capture_time, odometry.T_w_c, wheels_.distance_at(odometry.capture_time),
                          wheels_.epoch(), slip_since_keyframe_};
    slip_since_keyframe_ = false;
    const std::size_t measurements_before = ground_heights_.size() + wheel_scales_.size();
    if (config_.height.enabled) {
        if (const auto plane = ground_.fit(odometry.keyframe_points_c))
            ground_heights_.push_back({record.time, plane->height / config_.camera_height_m});
    }
    if (config_.wheels.enabled) measure_wheels(record);
    if (ground_heights_.size() + wheel_scales_.size() > measurements_before) last_measured_ = odometry.capture_time;
    keyframes_.push_back(record);
    keep_newest(keyframes_, kMaxKeyframeRecords);
    keep_window(ground_heights_, record.time);
    keep_window(wheel_scales_, record.time);
    fuse();
}

void ScaleEstimator::keep_window(std::deque<Measurement>& measurements, Timestamp newest) const {
    const auto count = static_cast<std::size_t>(config_.fusion.window_keyframes);
    while (measurements.size() > count && seconds_between(newest, measurements.front().time) > config_.fusion.window_s)
        measurements.pop_front();
}

void ScaleEstimator::fuse() {
    const ScaleFusionConfig& f = config_.fusion;
    const auto values = [](const std::deque<Measurement>& measurements) {
        std::vector<double> out;
        out.reserve(measurements.size());
        for (const Measurement& m : measurements) out.push_back(m.value);
        return out;
    };
    RobustEstimate height = robust_estimate(values(ground_heights_), f.outlier_mads, config_.height.uncertainty);
    if (height.inliers > 0) height.value = 1 / height.value;  // VO units per metre -> metres per VO unit
    RobustEstimate wheels = robust_estimate(values(wheel_scales_), f.outlier_mads, config_.wheels.uncertainty);
    if (!wheels_agree_with_height(height, wheels)) wheels = RobustEstimate{};
    out_.height_measurements = height.inliers;
    out_.wheel_measurements = wheels.inliers;
    const bool height_counts = height.inliers >= f.min_measurements;
    const bool wheels_count = wheels.inliers >= f.min_measurements;
    if (height_counts && wheels_count) {
        const double wh = 1 / (height.relative_sigma * height.relative_sigma);
        const double ww = 1 / (wheels.relative_sigma * wheels.relative_sigma);
        scale_ = (wh * height.value + ww * wheels.value) / (wh + ww);
        relative_sigma_ = 1 / std::sqrt(wh + ww);
        out_.source = ScaleSource::fused;
    } else if (wheels_count || height_counts) {
        const RobustEstimate& only = wheels_count ? wheels : height;
        scale_ = only.value;
        relative_sigma_ = only.relative_sigma;
        out_.source = wheels_count ? ScaleSource::wheels : ScaleSource::camera_height;
    } else if (wheels.inliers > 0 || height.inliers > 0) {
        // Too few measurements to trust: the best guess so far, never called metric.
        const RobustEstimate& some = wheels.inliers > 0 ? wheels : height;
        scale_ = some.value;
        relative_sigma_ = std::numeric_limits<double>::infinity();
        out_.source = wheels.inliers > 0 ? ScaleSource::wheels : ScaleSource::camera_height;
    }
    // No measurement in the window: the last scale holds.
}

bool ScaleEstimator::wheels_agree_with_height(const RobustEstimate& height, const RobustEstimate& wheels) {
    // Only two sources that both have measurements can be compared; the episode's state holds until they can be.
    if (height.inliers == 0 || wheels.inliers == 0) return !sources_disagree_;
    // A source with fewer measurements than it needs to count is judged by the spread of one measurement rather
    // than by its window's standard error, so that an early, noisy ground plane does not throw out good wheels.
    const auto sigma = [&](const RobustEstimate& estimate) {
        const int needed = config_.fusion.min_measurements;
        return estimate.inliers >= needed
                   ? estimate.relative_sigma
                   : estimate.relative_sigma * std::sqrt(static_cast<double>(needed) / estimate.inliers);
    };
    const double combined = std::hypot(sigma(height), sigma(wheels));
    const double difference = std::abs(wheels.value - height.value) / height.value;
    const bool agree = difference <= config_.fusion.disagreement_sigmas * combined;
    if (agree == !sources_disagree_) return agree;
    sources_disagree_ = !agree;
    if (sources_disagree_) {
        ++out_.scale_disagreements;
        log::warn(kLog,
                  log::str("wheel scale ", wheels.value, " m per VO unit (+-", 100 * sigma(wheels), " %, ",
                           wheels.inliers, " measurements) disagrees with the camera height's ", height.value, " (+-",
                           100 * sigma(height), " %, ", height.inliers, " measurements) by ", 100 * difference,
                           " %: the wheels are left out and the scale is not metric until "
                           "they agree (a wheel unit or radius, or vo.scale.camera_height_m, is wrong)"));
    } else {
        log::info(kLog, log::str("wheel scale ", wheels.value, " m per VO unit agrees with the camera height's ",
                                 height.value, " again (", 100 * difference, " % apart)"));
    }
    return agree;
}

void ScaleEstimator::integrate(const Odometry& odometry) {
    out_.has_pose = odometry.has_pose;
    out_.awaiting_scale = false;
    if (!odometry.has_pose) return;  // the last metric pose stays, as the VO's does
    const Eigen::Vector3d& position = odometry.T_w_c.translation();
    const Eigen::Vector3d motion = last_vo_position_ ? Eigen::Vector3d(position - *last_vo_position_) : position;
    last_vo_position_ = position;
    pending_vo_motion_ += motion;
    // A pose still at the origin (the initialisation's reference, a turn in place) is the same in any unit.
    if (!scale_ && config_.enabled && !pending_vo_motion_.isZero()) {
        if (!awaiting_since_) awaiting_since_ = odometry.capture_time;
        if (seconds_between(odometry.capture_time, *awaiting_since_) < config_.first_scale_wait_s) {
            out_.has_pose = false;
            out_.awaiting_scale = true;
            return;
        }
        scale_ = 1.0;  // waited long enough: VO units, relative_sigma stays infinite
    }
    metric_position_ += scale_.value_or(1.0) * pending_vo_motion_;
    pending_vo_motion_.setZero();
    out_.T_w_c = Pose(odometry.T_w_c.rotation(), metric_position_);
}

const MetricOdometry& ScaleEstimator::update(const Odometry& odometry) {
    if (reset_counter_ && *reset_counter_ != odometry.reset_counter) start_over();
    reset_counter_ = odometry.reset_counter;
    const bool tracked = odometry.has_pose && odometry.state == TrackingState::tracking;
    if (config_.enabled) {
        if (tracked && odometry.keyframe) {
            measure_at_keyframe(odometry);
        } else if (odometry.has_pose && keyframes_.empty()) {
            // The first pose is the origin the map initialises from: the first wheel pair starts there.
            keyframes_.push_back(KeyframeRecord{odometry.capture_time, odometry.T_w_c,
                                                wheels_.distance_at(odometry.capture_time), wheels_.epoch(), false});
        }
    }
    integrate(odometry);
    out_.metres_per_unit = scale_.value_or(1.0);
    out_.relative_sigma = relative_sigma_;
    out_.held_s = last_measured_ ? seconds_between(odometry.capture_time, *last_measured_) : 0.0;
    out_.sources_disagree = sources_disagree_;
    out_.scale_is_metric =
        config_.enabled && scale_ && relative_sigma_ <= config_.fusion.metric_below && !sources_disagree_;

    // Slip compares metres with the wheels: not while the pose waits for a measured scale, nor in VO units.
    // Nor while the wheels disagree with the camera height: one of the two is wrong, and so would be the ratio.
    if (config_.enabled && config_.slip.enabled && tracked && !wheels_.empty() && out_.has_pose &&
        out_.source != ScaleSource::none && !sources_disagree_) {
        const SlipEstimate& slip = slip_.update(odometry.capture_time, out_.T_w_c.translation(), wheels_);
        if (slip.slipping || (slip.known && slip.ratio > config_.slip.clear_ratio)) slip_since_keyframe_ = true;
    }
    out_.slip = slip_.estimate();
    out_.has_wheel_data = !wheels_.empty();
    Timestamp oldest = slip_.oldest_needed(odometry.capture_time);
    if (!keyframes_.empty()) oldest = std::min(oldest, keyframes_.front().time);
    wheels_.forget_before(oldest);
    return out_;
}

}  // namespace kuupvo::vo
