// Found by the replay_datasets fuzz target (make fuzz): OpenCV's YAML parser throws std::length_error, not its own
// cv::Exception, for some malformed files.
#include <doctest/doctest.h>

#include <filesystem>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "capture/replay/open_replay.hpp"
#include "test/support/data.hpp"

TEST_CASE("replay: a sensor.yaml that makes OpenCV's parser throw std::length_error is an error naming the file") {
    kuupvo::test::TempDir dir;
    const std::string camera = dir.file("mav0/cam0");
    kuupvo::test::write_file(camera + "/data.csv", "#timestamp [ns],filename\n1000,a.png\n");
    std::filesystem::create_directories(camera + "/data");
    REQUIRE(cv::imwrite(camera + "/data/a.png", cv::Mat(16, 16, CV_8UC1, cv::Scalar(128))));
    kuupvo::test::write_file(camera + "/sensor.yaml",
                             "%YAML:1.0\ncamera_model: pinhole\ndistortion_mAdel: radial-tangential\n"
                             "resolution: [16, 16]\nintrinsics: [10, 10, 8, 8]\ndistortion_coefficients: [0, 0, 0, 0]\n"
                             "T_BS:\n  rows: 4\n  :olsc 4\n  data: [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1,]0, 0, 0, 0, 1]\n");
    auto source = kuupvo::capture::open_replay(dir.path(), kuupvo::capture::ReplayConfig{});
    REQUIRE_FALSE(source.ok());
    CHECK(source.message().find("sensor.yaml: cannot parse: basic_string") != std::string::npos);
}
