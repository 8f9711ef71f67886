// kuupvo-synth: renders a synthetic lunar-analogue sequence with exact ground truth (see --help).
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <functional>
#include <iostream>
#include <string>
#include <vector>

#include "common/config/json_visitors.hpp"
#include "common/log.hpp"
#include "common/progress_bar.hpp"
#include "common/text_file.hpp"
#include "tools/synth/board_scene.hpp"
#include "tools/synth/sequence.hpp"
#include "tools/synth/synth_cli.hpp"

namespace {

using Clock = std::chrono::steady_clock;

/// CPU time of this thread [s]: the machine may be shared, and the budget is for one core.
double thread_cpu_seconds() {
    timespec t{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

double seconds_since(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

/// Renders up to 50 frames without writing them and prints the CPU time per frame.
int bench(int frames_in_all, int width, int height, const std::function<cv::Mat(int)>& render) {
    const int frames = std::min(frames_in_all, 50);
    std::vector<double> ms;
    const auto wall_start = Clock::now();
    for (int k = 0; k < frames; ++k) {
        const double start = thread_cpu_seconds();
        const cv::Mat image = render(k);
        ms.push_back(1e3 * (thread_cpu_seconds() - start));
    }
    const double wall_ms = 1e3 * seconds_since(wall_start) / frames;
    std::vector<double> sorted = ms;
    std::sort(sorted.begin(), sorted.end());
    double sum = 0;
    for (double m : ms) sum += m;
    std::printf(
        "render %dx%d, %d frames, CPU time of one thread: mean %.1f ms, median %.1f ms, max %.1f ms per "
        "frame (wall %.1f ms)\n",
        width, height, frames, sum / frames, sorted[sorted.size() / 2], sorted.back(), wall_ms);
    return 0;
}

int board_views(const kuupvo::synth::SynthOptions& options) {
    using namespace kuupvo;
    auto scene = synth::BoardScene::create(options.params);
    if (!scene) {
        std::cerr << "kuupvo-synth: " << scene.message() << "\n";
        return 2;
    }
    const synth::BoardScene& views = **scene;
    if (options.bench)
        return bench(views.views(), views.camera().width(), views.camera().height(),
                     [&views](int k) { return views.render(k); });
    kuupvo::ProgressBar bar("views");
    const auto status = synth::write_board_views(views, options.out_dir, [&](int done, int total) {
        bar.update(static_cast<std::uint64_t>(done), static_cast<std::uint64_t>(total));
    });
    bar.finish();
    if (!status) {
        std::cerr << "kuupvo-synth: " << status.message() << "\n";
        return 1;
    }
    log::info("synth",
              log::str("wrote ", views.views(), " views of ", views.board().description(), " to ", options.out_dir));
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    using namespace kuupvo;
    auto options = synth::parse_arguments(std::vector<std::string>(argv + 1, argv + argc));
    if (!options) {
        std::cerr << "kuupvo-synth: " << options.message() << "\n";
        return 2;
    }
    if (options->help) {
        std::cout << synth::usage();
        return 0;
    }
    if (options->print_params) {
        std::cout << config::write(options->params).dump(2) << "\n";
        return 0;
    }
    // Before the rendering, which takes minutes: a mistyped output folder fails at once.
    if (!options->bench) {
        if (auto writable = check_writable_folder(options->out_dir); !writable) {
            std::cerr << "kuupvo-synth: " << writable.message() << "\n";
            return 2;
        }
    }
    if (options->params.scene == synth::SceneType::board) return board_views(*options);
    const auto start = Clock::now();
    auto sequence = synth::Sequence::create(options->params);
    if (!sequence) {
        std::cerr << "kuupvo-synth: " << sequence.message() << "\n";
        return 2;
    }
    log::info("synth", log::str("scene built in ", static_cast<int>(1e3 * seconds_since(start)), " ms"));
    if (options->bench) {
        synth::Sequence& frames = **sequence;
        return bench(frames.frames(), frames.camera().width(), frames.camera().height(),
                     [&frames](int k) { return frames.render(k); });
    }

    kuupvo::ProgressBar bar("frames");
    const auto status = synth::write_sequence(**sequence, options->out_dir, [&](int done, int total) {
        bar.update(static_cast<std::uint64_t>(done), static_cast<std::uint64_t>(total));
    });
    bar.finish();
    if (!status) {
        std::cerr << "kuupvo-synth: " << status.message() << "\n";
        return 1;
    }
    log::info("synth", log::str("wrote ", options->params.frames, " frames to ", options->out_dir, " in ",
                                static_cast<int>(seconds_since(start)), " s"));
    return 0;
}
