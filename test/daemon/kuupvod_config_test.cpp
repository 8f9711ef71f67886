#include <doctest/doctest.h>

#include <filesystem>

#include "common/config/json_visitors.hpp"
#include "daemon/kuupvod_config.hpp"
#include "test/support/data.hpp"

using kuupvo::test::source_path;
namespace fs = std::filesystem;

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
        CHECK_MESSAGE(config.ok(), entry.path().filename().string() << ": " << (config.ok() ? "" : config.message()));
    }
    CHECK(files >= 4);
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
