// kuupvo-calibrate: calibrates a camera from views of a chessboard or ChArUco board (see --help).
#include <iostream>
#include <string>
#include <vector>

#include "common/text_file.hpp"
#include "tools/calibrate/calibrate_cli.hpp"

int main(int argc, char** argv) {
    using namespace kuupvo::calibrate;
    auto options = parse_arguments(std::vector<std::string>(argv + 1, argv + argc));
    if (!options) {
        std::cerr << "kuupvo-calibrate: " << options.message() << "\n";
        return 2;
    }
    if (options->help) {
        std::cout << usage();
        return 0;
    }
    // Before the work: a calibration takes minutes, and its result must not be lost to a mistyped --out.
    if (auto writable = kuupvo::check_writable_folder(options->out_dir); !writable) {
        std::cerr << "kuupvo-calibrate: --out: " << writable.message() << "\n";
        return 2;
    }
    auto run = run_calibration(*options);
    if (!run) {
        std::cerr << "kuupvo-calibrate: " << run.message() << "\n";
        return 1;
    }
    std::cout << report_text(run->calibration, run->coverage, run->inputs) << "\n"
              << "camera block (written to " << options->out_dir << "/camera.json):\n"
              << camera_block(run->calibration.camera);
    return 0;
}
