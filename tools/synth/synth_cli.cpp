#include "tools/synth/synth_cli.hpp"

#include <array>
#include <string_view>

#include <nlohmann/json.hpp>

#include "common/config/json_visitors.hpp"

namespace kuupvo::synth {
namespace {

struct Shorthand {
    std::string_view flag;
    std::string_view key;  ///< dotted path in the parameters
    std::string_view help;
};

constexpr std::array<Shorthand, 18> kShorthands{{
    {"--scene", "scene", "terrain | board: a drive, or views of a calibration board (terrain)"},
    {"--board", "board.pattern.type", "chessboard | charuco: the board of --scene board (chessboard)"},
    {"--trajectory", "trajectory.type", "straight | square | figure8 | tank-turn | random (square)"},
    {"--frames", "frames", "number of frames (400)"},
    {"--fps", "fps", "frame rate [Hz] (20)"},
    {"--seed", "seed", "seed of the terrain, the random drive and the noise (1)"},
    {"--speed", "trajectory.speed_mps", "driving speed [m/s] (0.2)"},
    {"--turn-rate", "trajectory.turn_rate_deg_s", "in-place turn rate [deg/s] (20)"},
    {"--model", "camera.model", "fisheye | pinhole, or kannala_brandt | pinhole_radtan (fisheye)"},
    {"--fov", "camera.fov_deg", "horizontal field of view [deg] (160)"},
    {"--width", "camera.width", "image width [px] (1280)"},
    {"--height", "camera.height", "image height [px] (720)"},
    {"--lighting", "lighting.mode", "sun | ceiling (sun)"},
    {"--sun-elevation", "lighting.sun_elevation_deg", "sun elevation [deg] (10)"},
    {"--sun-azimuth", "lighting.sun_azimuth_deg", "sun azimuth from world +x [deg] (60)"},
    {"--noise", "sensor.noise_sigma", "sensor noise [grey levels] (1.5)"},
    {"--blur", "sensor.motion_blur_samples", "renders averaged per frame for motion blur, 1 = off (1)"},
    {"--terrain-size", "terrain.size_m", "side of the terrain [m] (102.4)"},
}};

/// A number or boolean when the text is one, otherwise the text itself as a string.
nlohmann::json value_of_text(const std::string& text) {
    const nlohmann::json parsed = nlohmann::json::parse(text, nullptr, false);
    if (!parsed.is_discarded() && (parsed.is_number() || parsed.is_boolean())) return parsed;
    return text;
}

Status set_key(nlohmann::json& document, std::string_view key, nlohmann::json value) {
    nlohmann::json* node = &document;
    std::string_view rest = key;
    while (true) {
        const auto dot = rest.find('.');
        const std::string part(rest.substr(0, dot));
        if (part.empty()) return make_error("'" + std::string(key) + "' is not a parameter path");
        if (!node->is_object()) return make_error(std::string(key) + ": '" + part + "' is inside a value");
        if (dot == std::string_view::npos) {
            (*node)[part] = std::move(value);
            return {};
        }
        node = &(*node)[part];
        if (node->is_null()) *node = nlohmann::json::object();
        rest = rest.substr(dot + 1);
    }
}

}  // namespace

std::string usage() {
    std::string text =
        "kuupvo-synth: render a synthetic lunar-analogue sequence with exact ground truth\n"
        "\n"
        "usage: kuupvo-synth [options] --out DIR\n"
        "       kuupvo-synth [options] --bench\n"
        "\n"
        "  --out DIR          write image_0/%06d.png, times.txt, poses.txt, groundtruth.txt, camera.json,\n"
        "                     wheel_odometry.txt, slip_episodes.txt and params.json into DIR; with --scene board,\n"
        "                     one view of the board per frame: image_0/%06d.png, camera.json, board_poses.txt\n"
        "                     and params.json (set the board with --set board.pattern.columns=12 and so on)\n"
        "  --params FILE      start from a params.json (e.g. one written before; options below override it)\n"
        "  --set KEY=VALUE    set any parameter by its path, e.g. --set camera.pitch_down_deg=12\n";
    for (const Shorthand& s : kShorthands) {
        std::string flag(s.flag);
        flag += " X";
        flag.resize(std::max<std::size_t>(flag.size() + 1, 19), ' ');
        text += "  " + flag + std::string(s.help) + "\n";
    }
    text +=
        "  --bench            render up to 50 frames without writing and print the time per frame\n"
        "  --print-params     print the effective parameters (every key, with defaults) and stop\n"
        "  --help             this text\n"
        "\n"
        "Same parameters and seed give byte-identical images.\n";
    return text;
}

Result<SynthOptions> parse_arguments(const std::vector<std::string>& arguments) {
    SynthOptions options;
    nlohmann::json document = nlohmann::json::object();
    std::vector<std::pair<std::string, nlohmann::json>> overrides;
    for (std::size_t i = 0; i < arguments.size(); ++i) {
        const std::string& argument = arguments[i];
        auto next = [&]() -> Result<std::string> {
            if (i + 1 >= arguments.size()) return make_error(argument + " needs a value");
            return arguments[++i];
        };
        if (argument == "--help" || argument == "-h") {
            options.help = true;
        } else if (argument == "--bench") {
            options.bench = true;
        } else if (argument == "--print-params") {
            options.print_params = true;
        } else if (argument == "--out") {
            auto value = next();
            if (!value) return value.error();
            options.out_dir = *value;
        } else if (argument == "--params") {
            auto value = next();
            if (!value) return value.error();
            auto parsed = config::parse_file(*value);
            if (!parsed) return parsed.error();
            document = std::move(parsed).value();
        } else if (argument == "--set") {
            auto value = next();
            if (!value) return value.error();
            const auto equals = value->find('=');
            if (equals == std::string::npos) return make_error("--set takes KEY=VALUE, got '" + *value + "'");
            overrides.emplace_back(value->substr(0, equals), value_of_text(value->substr(equals + 1)));
        } else {
            const Shorthand* shorthand = nullptr;
            for (const Shorthand& s : kShorthands)
                if (s.flag == argument) shorthand = &s;
            if (!shorthand) return make_error("unknown option '" + argument + "' (see --help)");
            auto value = next();
            if (!value) return value.error();
            std::string text = *value;
            if (shorthand->key == "camera.model") {
                if (text == "fisheye") text = "kannala_brandt";
                if (text == "pinhole") text = "pinhole_radtan";
            }
            overrides.emplace_back(std::string(shorthand->key), value_of_text(text));
        }
    }
    if (options.help) return options;
    for (auto& [key, value] : overrides)
        if (auto ok = set_key(document, key, std::move(value)); !ok) return ok.error();
    auto params = config::read(document, SynthParams{});
    if (!params) return params.error();
    options.params = std::move(params).value();
    if (options.out_dir.empty() && !options.bench && !options.print_params)
        return make_error("no output folder: give --out DIR (or --bench, --print-params, --help)");
    return options;
}

}  // namespace kuupvo::synth
