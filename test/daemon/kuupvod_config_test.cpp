#include <doctest/doctest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/config/json_visitors.hpp"
#include "daemon/kuupvod_config.hpp"
#include "test/support/data.hpp"

using kuupvo::test::source_path;
namespace fs = std::filesystem;

namespace {
std::string read_text(const std::string& file) {
    std::ifstream in(file);
    std::ostringstream out;
    out << in.rdbuf();
    return out.str();
}

void collect_key_paths(const nlohmann::json& node, const std::string& prefix, std::vector<std::string>& out) {
    for (const auto& [key, value] : node.items()) {
        const std::string path = prefix.empty() ? key : prefix + "." + key;
        if (value.is_object()) {
            collect_key_paths(value, path, out);
        } else {
            out.push_back(path);
        }
    }
}

/// The full path of every key of the built-in config, as "vo.features.type".
std::vector<std::string> default_key_paths() {
    std::vector<std::string> paths;
    collect_key_paths(nlohmann::json::parse(kuupvo::daemon::config_to_json(kuupvo::daemon::KuupvodConfig{}).dump()),
                      "", paths);
    return paths;
}
}  // namespace

TEST_CASE("kuupvod config: config/default.json is exactly the built-in defaults") {
    auto shipped = kuupvo::config::parse_file(source_path("config/default.json"));
    REQUIRE_MESSAGE(shipped.ok(), shipped.message());
    const auto defaults = nlohmann::json::parse(kuupvo::daemon::config_to_json(kuupvo::daemon::KuupvodConfig{}).dump());
    CHECK_MESSAGE(*shipped == defaults, "regenerate it with: build/bin/kuupvod --print-config > config/default.json");
}

TEST_CASE("kuupvod config: every shipped config file loads") {
    int files = 0;
    for (const auto& entry : fs::directory_iterator(source_path("config"))) {
        if (entry.path().extension() != ".json") continue;
        ++files;
        auto config = kuupvo::daemon::load_config(entry.path().string());
        CHECK_MESSAGE(config.ok(), entry.path().filename().string() << ": "
                                                                     << (config.ok() ? "" : config.message()));
    }
    CHECK(files >= 4);
}

TEST_CASE("kuupvod config: config/README.md documents every key") {
    const std::string readme = read_text(source_path("config/README.md"));
    const std::vector<std::string> paths = default_key_paths();
    REQUIRE(!paths.empty());
    for (const auto& path : paths) CHECK_MESSAGE(readme.find("`" + path + "`") != std::string::npos, path);
}

TEST_CASE("kuupvod config: every key config/README.md documents exists") {
    const std::vector<std::string> paths = default_key_paths();
    std::istringstream readme(read_text(source_path("config/README.md")));
    int rows = 0;
    bool in_keys = false;  // the key tables follow the table of shipped files, from the first section on
    for (std::string line; std::getline(readme, line);) {
        if (line.rfind("## ", 0) == 0) in_keys = true;
        if (!in_keys || line.rfind("| `", 0) != 0) continue;
        const std::string key = line.substr(3, line.find('`', 3) - 3);
        ++rows;
        CHECK_MESSAGE(std::find(paths.begin(), paths.end(), key) != paths.end(), key);
    }
    CHECK(rows == static_cast<int>(paths.size()));
}

TEST_CASE("kuupvod config: a bad file names the file and the key path") {
    kuupvo::test::TempDir dir;
    kuupvo::test::write_file(dir.file("bad.json"), R"({"camera": {"fx": -5}, "replay": {"formt": "kitti"}})");
    auto config = kuupvo::daemon::load_config(dir.file("bad.json"));
    REQUIRE_FALSE(config.ok());
    CHECK(config.message().find("bad.json: invalid config") != std::string::npos);
    CHECK(config.message().find("camera.fx: -5 is not in") != std::string::npos);
    CHECK(config.message().find("replay.formt: unknown key (did you mean 'format'?)") != std::string::npos);
}

TEST_CASE("kuupvod config: the keyframe rules that moved from vo.tracking name their new keys") {
    auto config = kuupvo::daemon::config_from_json(nlohmann::json::parse(
        R"({"vo": {"tracking": {"keyframe_below_inliers": 50, "keyframe_below_peak_share": 0.5}}})"));
    REQUIRE_FALSE(config.ok());
    CHECK(config.message() ==
          "vo.tracking.keyframe_below_inliers: this key moved to vo.keyframe.below_inliers\n"
          "vo.tracking.keyframe_below_peak_share: this key moved to vo.keyframe.below_peak_share");
    auto moved = kuupvo::daemon::config_from_json(
        nlohmann::json::parse(R"({"vo": {"keyframe": {"below_inliers": 50, "below_peak_share": 0.5}}})"));
    REQUIRE_MESSAGE(moved.ok(), moved.message());
    CHECK(moved->vo.keyframe.below_inliers == 50);
    CHECK(moved->vo.keyframe.below_peak_share == 0.5);
}

TEST_CASE("kuupvod config: the rover camera config is marked as awaiting calibration") {
    auto config = kuupvo::daemon::load_config(source_path("config/imx219-160.json"));
    REQUIRE(config.ok());
    CHECK(config->camera.model == kuupvo::CameraModelType::kannala_brandt);
    CHECK_FALSE(config->camera.calibrated);
}
