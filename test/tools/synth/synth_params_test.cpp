#include <doctest/doctest.h>

#include "common/config/json_visitors.hpp"
#include "tools/synth/synth_cli.hpp"

using kuupvo::synth::parse_arguments;
using kuupvo::synth::SynthParams;

namespace {
std::string error_of(const std::vector<std::string>& arguments) {
    auto options = parse_arguments(arguments);
    return options ? std::string("(accepted)") : options.message();
}
}  // namespace

TEST_CASE("synth CLI: shorthands set the parameters they name") {
    auto options = parse_arguments({"--trajectory", "tank-turn", "--frames", "12", "--model", "pinhole", "--fov", "90",
                                    "--lighting", "ceiling", "--set", "camera.pitch_down_deg=12", "--out", "x"});
    REQUIRE(options.ok());
    CHECK(options->params.trajectory.type == kuupvo::synth::TrajectoryType::tank_turn);
    CHECK(options->params.frames == 12);
    CHECK(options->params.camera.model == kuupvo::CameraModelType::pinhole_radtan);
    CHECK(options->params.camera.fov_deg == doctest::Approx(90));
    CHECK(options->params.lighting.mode == kuupvo::synth::LightingMode::ceiling);
    CHECK(options->params.camera.pitch_down_deg == doctest::Approx(12));
    CHECK(options->out_dir == "x");
}

TEST_CASE("synth CLI: bad parameters give errors that name the key") {
    CHECK(error_of({"--frames", "-5", "--bench"}) == "frames: -5 is not in [1, 1000000]");
    CHECK(error_of({"--trajectory", "loop", "--bench"}).find("trajectory.type: 'loop' is not one of: straight") == 0);
    CHECK(error_of({"--fov", "200", "--bench"}) == "camera.fov_deg: 200 is not in [1.0, 180.0]");
    CHECK(error_of({"--model", "pinhole", "--fov", "170", "--bench"}).find("camera.fov_deg: a pinhole lens needs") ==
          0);
    CHECK(error_of({"--frames", "ten", "--bench"}).find("frames:") == 0);
    CHECK(error_of({"--set", "camera.no_such_key=1", "--bench"}).find("camera.no_such_key") != std::string::npos);
    CHECK(error_of({"--wobble", "--bench"}) == "unknown option '--wobble' (see --help)");
    CHECK(error_of({"--frames"}) == "--frames needs a value");
    CHECK(error_of({"--frames", "3"}).find("no output folder") == 0);
    CHECK(error_of({"--params", "/nonexistent/params.json", "--bench"}).find("/nonexistent/params.json") !=
          std::string::npos);
}

TEST_CASE("synth params: written and read back strictly, they are the same") {
    SynthParams p;
    p.frames = 77;
    p.seed = 12345;
    p.trajectory.type = kuupvo::synth::TrajectoryType::figure8;
    p.camera.distortion = {0.01, -0.002, 0.0005, -0.0001};
    p.sensor.motion_blur_samples = 3;
    const nlohmann::ordered_json written = kuupvo::config::write(p);
    auto read = kuupvo::config::read(nlohmann::json::parse(written.dump()), SynthParams{});
    REQUIRE(read.ok());
    CHECK(kuupvo::config::write(*read) == written);
    CHECK(read->camera.distortion.size() == 4);
}
