#pragma once
// Everything that defines a synthetic sequence. params.json in the output folder is this struct, written with
// config::write; reading it back with config::read (strict) and the same seed renders the same images again.
#include <array>
#include <vector>

#include "common/camera_calibration.hpp"
#include "common/config/schema.hpp"
#include "vo/calibration/calibration_board.hpp"

namespace kuupvo::synth {

struct TerrainParams {
    double size_m = 102.4;                ///< side of the square terrain [m], [10, 2000]
    double cell_m = 0.05;                 ///< heightfield grid spacing [m], [0.01, 1]
    double undulation_amplitude_m = 0.6;  ///< height of the gentle large-scale relief [m], [0, 20]
    double undulation_wavelength_m = 25;  ///< longest wavelength of that relief [m], [1, 1000]
    double craters_per_100m2 = 3.0;       ///< craters of radius >= crater_min_radius_m per 100 m^2, [0, 1000]
    double crater_min_radius_m = 0.25;    ///< smallest crater radius [m], [0.05, 100]
    double crater_max_radius_m = 15;      ///< largest crater radius [m], [0.05, 500]
    double boulders_per_100m2 = 20.0;     ///< boulders per 100 m^2, [0, 10000]
    double boulder_max_radius_m = 0.4;    ///< largest boulder radius [m] (smallest is a fifth of it), [0.02, 5]
    double texture_contrast = 1.0;        ///< scale of the regolith albedo texture, [0, 3]
};

template <class V>
void describe(V& v, TerrainParams& c) {
    v.field("size_m", c.size_m, config::Range<double>{10, 2000});
    v.field("cell_m", c.cell_m, config::Range<double>{0.01, 1});
    v.check(c.size_m / c.cell_m <= 16384, "cell_m", "gives more than 16384 cells per side; use a larger cell_m");
    v.field("undulation_amplitude_m", c.undulation_amplitude_m, config::Range<double>{0, 20});
    v.field("undulation_wavelength_m", c.undulation_wavelength_m, config::Range<double>{1, 1000});
    v.field("craters_per_100m2", c.craters_per_100m2, config::Range<double>{0, 1000});
    v.field("crater_min_radius_m", c.crater_min_radius_m, config::Range<double>{0.05, 100});
    v.field("crater_max_radius_m", c.crater_max_radius_m, config::Range<double>{0.05, 500});
    v.check(c.crater_min_radius_m <= c.crater_max_radius_m, "crater_max_radius_m",
            "must not be smaller than crater_min_radius_m");
    v.field("boulders_per_100m2", c.boulders_per_100m2, config::Range<double>{0, 10000});
    v.field("boulder_max_radius_m", c.boulder_max_radius_m, config::Range<double>{0.02, 5});
    v.field("texture_contrast", c.texture_contrast, config::Range<double>{0, 3});
}

enum class LightingMode { sun, ceiling };

inline constexpr std::array<config::Name<LightingMode>, 2> kLightingModeNames{{
    {"sun", LightingMode::sun},
    {"ceiling", LightingMode::ceiling},
}};

struct LightingParams {
    LightingMode mode = LightingMode::sun;  ///< sun: one hard light with cast shadows; ceiling: soft even light
    double sun_elevation_deg = 10;          ///< sun above the horizon [deg], [1, 90]
    double sun_azimuth_deg = 60;            ///< direction the sun is in, counter-clockwise from world +x [deg]
    double ambient = 0.01;                  ///< light in shadow relative to the sun (earthshine) [0, 1]
};

template <class V>
void describe(V& v, LightingParams& c) {
    v.choice("mode", c.mode, kLightingModeNames);
    v.field("sun_elevation_deg", c.sun_elevation_deg, config::Range<double>{1, 90});
    v.field("sun_azimuth_deg", c.sun_azimuth_deg, config::Range<double>{-360, 360});
    v.field("ambient", c.ambient, config::Range<double>{0, 1});
}

struct CameraParams {
    CameraModelType model = CameraModelType::kannala_brandt;  ///< lens model, as the camera block names it
    int width = 1280;                                         ///< image width [px]
    int height = 720;                                         ///< image height [px]
    double fov_deg = 160;            ///< horizontal field of view [deg], (0, 180]; pinhole below 160
    std::vector<double> distortion;  ///< lens coefficients as the camera block takes them; empty: ideal lens
    double mount_height_m = 0.4;     ///< camera height above the ground under the rover [m], [0.05, 5]
    double mount_forward_m = 0.25;   ///< camera ahead of the rover's turning centre [m], [-5, 5]
    double pitch_down_deg = 15;      ///< optical axis below the rover's forward axis [deg], [-45, 89]
};

template <class V>
void describe(V& v, CameraParams& c) {
    v.choice("model", c.model, kCameraModelNames);
    v.field("width", c.width, config::Range<int>{16, 8192});
    v.field("height", c.height, config::Range<int>{16, 8192});
    v.field("fov_deg", c.fov_deg, config::Range<double>{1, 180});
    v.check(c.model != CameraModelType::pinhole_radtan || c.fov_deg < 160, "fov_deg",
            "a pinhole lens needs a field of view below 160 degrees");
    v.field("distortion", c.distortion);
    v.field("mount_height_m", c.mount_height_m, config::Range<double>{0.05, 5});
    v.field("mount_forward_m", c.mount_forward_m, config::Range<double>{-5, 5});
    v.field("pitch_down_deg", c.pitch_down_deg, config::Range<double>{-45, 89});
}

enum class TrajectoryType { straight, square, figure8, tank_turn, random };

inline constexpr std::array<config::Name<TrajectoryType>, 5> kTrajectoryTypeNames{{
    {"straight", TrajectoryType::straight},
    {"square", TrajectoryType::square},
    {"figure8", TrajectoryType::figure8},
    {"tank-turn", TrajectoryType::tank_turn},
    {"random", TrajectoryType::random},
}};

struct TrajectoryParams {
    TrajectoryType type = TrajectoryType::square;
    double speed_mps = 0.2;       ///< driving speed [m/s], [0.01, 2]
    double turn_rate_deg_s = 20;  ///< in-place turn rate [deg/s], [1, 180]
    double side_m = 2.0;          ///< square: side length [m], [0.1, 100]
    double radius_m = 1.5;        ///< figure8: radius of each loop [m], [0.2, 100]
    double wheelbase_m = 0.5;     ///< distance between front and rear wheels [m] (sets the tilt), [0.05, 5]
    double track_m = 0.45;        ///< distance between left and right wheels [m], [0.05, 5]
    /// A turn in place at the start, before the trajectory (the rover's tank turn before it drives off: nothing to
    /// initialise a map from) [deg], positive to the left, [-360, 360]; 0: none.
    double start_turn_deg = 0;
};

template <class V>
void describe(V& v, TrajectoryParams& c) {
    v.choice("type", c.type, kTrajectoryTypeNames);
    v.field("speed_mps", c.speed_mps, config::Range<double>{0.01, 2});
    v.field("turn_rate_deg_s", c.turn_rate_deg_s, config::Range<double>{1, 180});
    v.field("side_m", c.side_m, config::Range<double>{0.1, 100});
    v.field("radius_m", c.radius_m, config::Range<double>{0.2, 100});
    v.field("wheelbase_m", c.wheelbase_m, config::Range<double>{0.05, 5});
    v.field("track_m", c.track_m, config::Range<double>{0.05, 5});
    v.field("start_turn_deg", c.start_turn_deg, config::Range<double>{-360, 360});
}

struct SensorParams {
    double noise_sigma = 1.5;         ///< Gaussian read noise [grey levels], [0, 50]
    double gamma = 1.0;               ///< output encoding: grey = 255 * radiance^(1/gamma), [0.2, 5]
    double gain = 1.0;                ///< exposure multiplier, [0.01, 100]
    double exposure_variation = 0.0;  ///< relative amplitude of slow automatic-exposure changes, [0, 0.9]
    double exposure_period_s = 8;     ///< period of those changes [s], [0.1, 1000]
    int motion_blur_samples = 1;      ///< renders averaged over the exposure; 1 disables blur, [1, 32]
    double exposure_time_s = 0.01;    ///< shutter time the blur spans [s], [0, 1]
};

template <class V>
void describe(V& v, SensorParams& c) {
    v.field("noise_sigma", c.noise_sigma, config::Range<double>{0, 50});
    v.field("gamma", c.gamma, config::Range<double>{0.2, 5});
    v.field("gain", c.gain, config::Range<double>{0.01, 100});
    v.field("exposure_variation", c.exposure_variation, config::Range<double>{0, 0.9});
    v.field("exposure_period_s", c.exposure_period_s, config::Range<double>{0.1, 1000});
    v.field("motion_blur_samples", c.motion_blur_samples, config::Range<int>{1, 32});
    v.field("exposure_time_s", c.exposure_time_s, config::Range<double>{0, 1});
}

struct WheelOdometryParams {
    double slip_sigma = 0.03;         ///< relative noise of each frame's distance increment, [0, 1]
    double scale_bias = 0.02;         ///< systematic relative error of the encoders (wheel radius), [-0.5, 0.5]
    double slip_episode_share = 0.1;  ///< share of the drive's time spent in slip episodes, [0, 0.5]
    double slip_episode_s = 2.0;      ///< length of one slip episode [s], [0.1, 1000]
    double slip_episode_ratio = 0.5;  ///< in an episode the rover moves this much less than its wheels turn:
                                      ///< they report 1 / (1 - ratio) times the true distance, [0, 0.95]
};

template <class V>
void describe(V& v, WheelOdometryParams& c) {
    v.field("slip_sigma", c.slip_sigma, config::Range<double>{0, 1});
    v.field("scale_bias", c.scale_bias, config::Range<double>{-0.5, 0.5});
    v.field("slip_episode_share", c.slip_episode_share, config::Range<double>{0, 0.5});
    v.field("slip_episode_s", c.slip_episode_s, config::Range<double>{0.1, 1000});
    v.field("slip_episode_ratio", c.slip_episode_ratio, config::Range<double>{0, 0.95});
}

enum class SceneType { terrain, board };

inline constexpr std::array<config::Name<SceneType>, 2> kSceneTypeNames{{
    {"terrain", SceneType::terrain},
    {"board", SceneType::board},
}};

/// Views of a calibration board held at random poses in front of the camera (scene "board"), one per frame.
struct BoardSceneParams {
    vo::BoardSpec pattern;       ///< the board, as kuupvo-calibrate's flags describe it
    double min_span_deg = 25;    ///< smallest angle the board's width subtends at the camera [deg], [1, 170]
    double max_span_deg = 60;    ///< largest such angle [deg], [1, 170]
    double max_tilt_deg = 50;    ///< largest angle between the board's normal and the line of sight [deg], [0, 80]
    double max_roll_deg = 30;    ///< largest turn of the board about its normal [deg], [0, 180]
    bool partial_views = false;  ///< ChArUco: views may show only part of the board (at least half its corners)
    double background = 0.4;     ///< radiance of the plain wall behind the board, [0, 1]
};

template <class V>
void describe(V& v, BoardSceneParams& c) {
    v.section("pattern", c.pattern);
    v.field("min_span_deg", c.min_span_deg, config::Range<double>{1, 170});
    v.field("max_span_deg", c.max_span_deg, config::Range<double>{1, 170});
    v.check(c.min_span_deg <= c.max_span_deg, "max_span_deg", "must not be smaller than min_span_deg");
    v.field("max_tilt_deg", c.max_tilt_deg, config::Range<double>{0, 80});
    v.field("max_roll_deg", c.max_roll_deg, config::Range<double>{0, 180});
    v.field("partial_views", c.partial_views);
    v.check(!c.partial_views || c.pattern.type == vo::BoardPattern::charuco, "partial_views",
            "needs a ChArUco pattern: a chessboard is found only when all of it is in view");
    v.field("background", c.background, config::Range<double>{0, 1});
}

struct SynthParams {
    SceneType scene = SceneType::terrain;  ///< terrain: a drive over regolith; board: views of a calibration board
    int frames = 400;                      ///< number of frames, [1, 1000000]
    double fps = 20;                       ///< frame rate [Hz], [0.1, 1000]
    int seed = 1;                          ///< seed of every random choice (terrain, random drive, noise), [0, 2^31-1]
    TerrainParams terrain;
    LightingParams lighting;
    CameraParams camera;
    TrajectoryParams trajectory;
    SensorParams sensor;
    WheelOdometryParams wheel_odometry;
    BoardSceneParams board;
};

template <class V>
void describe(V& v, SynthParams& c) {
    v.choice("scene", c.scene, kSceneTypeNames);
    v.field("frames", c.frames, config::Range<int>{1, 1000000});
    v.field("fps", c.fps, config::Range<double>{0.1, 1000});
    v.field("seed", c.seed, config::Range<int>{0, 2147483647});
    v.section("terrain", c.terrain);
    v.section("lighting", c.lighting);
    v.section("camera", c.camera);
    v.section("trajectory", c.trajectory);
    v.section("sensor", c.sensor);
    v.section("wheel_odometry", c.wheel_odometry);
    v.section("board", c.board);
}

}  // namespace kuupvo::synth
