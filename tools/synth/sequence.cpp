#include "tools/synth/sequence.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>

#include "common/config/json_visitors.hpp"
#include "common/log.hpp"
#include "common/text_file.hpp"
#include "common/trajectory/trajectory_io.hpp"
#include "tools/synth/random.hpp"

namespace kuupvo::synth {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr std::uint64_t kWheelStream = 7;
constexpr std::uint64_t kSlipEpisodeStream = 8;
/// Ground the camera may see beyond the farthest point of the drive, so the rover never looks off the edge close up.
constexpr double kTerrainMargin_m = 5.0;

}  // namespace

CameraCalibration calibration_of(const CameraParams& camera) {
    CameraCalibration c;
    c.model = camera.model;
    c.width = camera.width;
    c.height = camera.height;
    const double half_fov = 0.5 * camera.fov_deg * kPi / 180.0;
    const double half_width = 0.5 * camera.width;
    c.fx = c.fy =
        camera.model == CameraModelType::kannala_brandt ? half_width / half_fov : half_width / std::tan(half_fov);
    c.cx = 0.5 * (camera.width - 1);
    c.cy = 0.5 * (camera.height - 1);
    c.distortion = camera.distortion;
    c.calibrated = true;
    return c;
}

Result<std::unique_ptr<Sequence>> Sequence::create(const SynthParams& params) {
    auto camera = vo::CameraModel::create(calibration_of(params.camera));
    if (!camera) return make_error("camera: " + camera.message());
    // Motion blur looks half an exposure past the last frame.
    const double duration = (params.frames - 1) / params.fps + params.sensor.exposure_time_s;
    auto drive = Drive::plan(params.trajectory, duration, static_cast<std::uint64_t>(params.seed));
    if (!drive) return drive.error();
    const double half_extent = 0.5 * params.terrain.size_m;
    if (drive->max_radius() + kTerrainMargin_m > half_extent) {
        return make_error(log::str("trajectory: the drive reaches ", drive->max_radius(),
                                   " m from the start, too close to the terrain's edge at ", half_extent,
                                   " m; raise terrain.size_m or lower frames"));
    }
    const Drive& path = *drive;
    auto terrain = Terrain::generate(params.terrain, params.lighting, static_cast<std::uint64_t>(params.seed),
                                     [&path](double x, double y, double r) { return path.near_path(x, y, r + 0.1); });
    if (!terrain) return terrain.error();
    return std::unique_ptr<Sequence>(
        new Sequence(params, std::move(drive).value(), std::move(terrain).value(), std::move(camera).value()));
}

Sequence::Sequence(const SynthParams& params, Drive drive, Terrain terrain, vo::CameraModel camera)
    : params_(params),
      drive_(std::move(drive)),
      terrain_(std::move(terrain)),
      texture_(static_cast<std::uint64_t>(params.seed), params.terrain.texture_contrast),
      camera_(std::move(camera)),
      renderer_(camera_, terrain_, texture_, params.lighting),
      sensor_(params.sensor, static_cast<std::uint64_t>(params.seed)) {
    plan_slip_episodes();
}

void Sequence::plan_slip_episodes() {
    const WheelOdometryParams& w = params_.wheel_odometry;
    const double duration = time(params_.frames - 1);
    const int count = static_cast<int>(std::lround(w.slip_episode_share * duration / w.slip_episode_s));
    // Drawn start times, kept where the rover drives throughout (checked every 0.05 s) and clear of the others by
    // one episode length, so that every episode is one that wheels and vision can tell apart.
    const auto driving = [this](double a, double b) {
        for (double t = a; t < b; t += 0.05)
            if (drive_.state(std::min(t + 0.05, b)).distance <= drive_.state(t).distance) return false;
        return true;
    };
    Rng rng(static_cast<std::uint64_t>(params_.seed), kSlipEpisodeStream);
    const double earliest = 0.1 * duration, latest = duration - w.slip_episode_s;
    for (int attempt = 0; attempt < 1000 && static_cast<int>(slip_episodes_.size()) < count && latest > earliest;
         ++attempt) {
        const double start = rng.uniform(earliest, latest), end = start + w.slip_episode_s;
        const bool clear = std::none_of(slip_episodes_.begin(), slip_episodes_.end(), [&](const SlipEpisode& e) {
            return start < e.end_s + w.slip_episode_s && end > e.start_s - w.slip_episode_s;
        });
        if (clear && driving(start, end)) slip_episodes_.push_back(SlipEpisode{start, end, w.slip_episode_ratio});
    }
    std::sort(slip_episodes_.begin(), slip_episodes_.end(),
              [](const SlipEpisode& a, const SlipEpisode& b) { return a.start_s < b.start_s; });
}

cv::Mat Sequence::render(int frame, std::vector<Eigen::Vector3d>* ground_points) {
    const double t = time(frame);
    const int samples = params_.sensor.motion_blur_samples;
    cv::Mat radiance;
    if (samples == 1) {
        renderer_.render(camera_pose(t), radiance, ground_points);
        return sensor_.encode(radiance, frame, t);
    }
    // Motion blur: the shutter opens half an exposure before the frame's time and closes half an exposure after.
    radiance = cv::Mat::zeros(camera_.height(), camera_.width(), CV_32FC1);
    cv::Mat sample;
    for (int s = 0; s < samples; ++s) {
        const double offset = params_.sensor.exposure_time_s * (static_cast<double>(s) / (samples - 1) - 0.5);
        renderer_.render(camera_pose(std::max(0.0, t + offset)), sample);
        radiance += sample;
    }
    radiance /= samples;
    if (ground_points) renderer_.render(camera_pose(t), sample, ground_points);
    return sensor_.encode(radiance, frame, t);
}

std::vector<double> Sequence::wheel_odometry() const {
    Rng rng(static_cast<std::uint64_t>(params_.seed), kWheelStream);
    std::vector<double> distance(static_cast<std::size_t>(params_.frames), 0.0);
    double previous_true = drive_.state(0).distance, measured = 0;
    for (int k = 1; k < params_.frames; ++k) {
        const double now_true = drive_.state(time(k)).distance;
        double increment = now_true - previous_true;
        previous_true = now_true;
        const double t = time(k);
        for (const SlipEpisode& e : slip_episodes_)
            if (t > e.start_s && t <= e.end_s) increment /= 1.0 - e.ratio;
        measured +=
            increment * (1.0 + params_.wheel_odometry.scale_bias + params_.wheel_odometry.slip_sigma * rng.normal());
        distance[static_cast<std::size_t>(k)] = measured;
    }
    return distance;
}

Status write_camera_and_params(const std::filesystem::path& folder, const CameraCalibration& camera,
                               const SynthParams& params) {
    nlohmann::json camera_document;
    camera_document["camera"] = config::write(camera);
    if (auto ok = write_text_file((folder / "camera.json").string(), camera_document.dump(2) + "\n"); !ok) return ok;
    return write_text_file((folder / "params.json").string(), config::write(params).dump(2) + "\n");
}

Status write_images(const std::filesystem::path& folder, int count, const std::function<cv::Mat(int)>& render,
                    const Progress& progress) {
    std::error_code ec;
    std::filesystem::create_directories(folder, ec);
    if (ec) return make_error("cannot create " + folder.string() + ": " + ec.message());
    for (int k = 0; k < count; ++k) {
        char name[32];
        std::snprintf(name, sizeof name, "%06d.png", k);
        const std::filesystem::path file = folder / name;
        if (!cv::imwrite(file.string(), render(k))) return make_error("cannot write " + file.string());
        if (progress) progress(k + 1, count);
    }
    return {};
}

namespace {

std::string format(const char* pattern, double a) {
    char buffer[64];
    std::snprintf(buffer, sizeof buffer, pattern, a);
    return buffer;
}

}  // namespace

Status write_sequence(Sequence& sequence, const std::string& folder, const Progress& progress) {
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::path root(folder);
    fs::create_directories(root, ec);
    if (ec) return make_error("cannot create " + root.string() + ": " + ec.message());
    if (auto ok = write_camera_and_params(root, sequence.camera().calibration(), sequence.params()); !ok) return ok;

    kuupvo::Trajectory ground_truth;  // T_w_c at each frame
    std::string wheel =
        "# timestamp [s], distance [m]: the rover centre's path length from the wheel encoders "
        "(mean of left and right, so in-place turns add nothing), with slip noise, scale bias and the slip episodes "
        "of slip_episodes.txt\n";
    const std::vector<double> encoder = sequence.wheel_odometry();
    for (int k = 0; k < sequence.frames(); ++k) {
        const Timestamp stamp = Timestamp::from_seconds(sequence.time(k));
        ground_truth.stamps.push_back(stamp);
        ground_truth.poses.push_back(sequence.camera_pose(stamp.seconds()));
        wheel += format("%.9f", stamp.seconds()) + " " + format("%.6f", encoder[static_cast<std::size_t>(k)]) + "\n";
    }
    if (auto ok = write_kitti((root / "poses.txt").string(), ground_truth, (root / "times.txt").string()); !ok)
        return ok;
    if (auto ok = write_tum((root / "groundtruth.txt").string(), ground_truth); !ok) return ok;
    if (auto ok = write_text_file((root / "wheel_odometry.txt").string(), wheel); !ok) return ok;
    std::string slips =
        "# start [s], end [s], slip ratio: the true wheel-slip episodes, in which the rover moved "
        "(1 - ratio) times as far as the wheels report\n";
    for (const Sequence::SlipEpisode& e : sequence.slip_episodes())
        slips += format("%.3f", e.start_s) + " " + format("%.3f", e.end_s) + " " + format("%.3f", e.ratio) + "\n";
    if (auto ok = write_text_file((root / "slip_episodes.txt").string(), slips); !ok) return ok;
    if (auto ok = write_text_file((root / "wheel_odometry.txt").string(), wheel); !ok) return ok;
    return write_images(
        root / "image_0", sequence.frames(), [&sequence](int k) { return sequence.render(k); }, progress);
}

}  // namespace kuupvo::synth
