// kuupvo-eval: compares an estimated trajectory with a reference and prints APE, RPE, the KITTI metric and the
// coverage (see --help).
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "common/command_line_tool.hpp"
#include "common/text_file.hpp"
#include "common/trajectory/trajectory_io.hpp"
#include "tools/eval/evaluation.hpp"
#include "tools/eval/lcm_log_trajectory.hpp"
#include "tools/eval/options.hpp"
#include "tools/eval/plot.hpp"

namespace {

using namespace kuupvo;

kuupvo::Result<Trajectory> read_input(const std::string& file, TrajectoryFormat format, const std::string& times_file) {
    if (eval::is_lcm_log(file)) return eval::read_pose_log(file);
    if (format == TrajectoryFormat::kitti) return read_kitti(file, times_file);
    return read_trajectory(file, format);
}

std::string executable_dir(const char* argv0) {
    std::error_code ec;
    const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
    return (ec ? std::filesystem::absolute(argv0) : self).parent_path().string();
}

int fail(const std::string& message) { return kuupvo::fail("kuupvo-eval", message); }

}  // namespace

int main(int argc, char** argv) {
    const std::vector<std::string> args(argv + 1, argv + argc);
    auto cl = eval::parse_command_line(args);
    if (!cl) return fail(cl.message());
    if (cl->help) {
        std::cout << eval::usage();
        return 0;
    }
    // The output files and the plot script are checked before the work, so that a mistyped path fails at once.
    for (const std::string* file : {&cl->json_file, &cl->plot_file}) {
        if (file->empty()) continue;
        if (auto writable = check_writable(*file); !writable) return fail(writable.message());
    }
    std::string plot_script;
    if (!cl->plot_file.empty()) {
        auto script = eval::find_plot_script(executable_dir(argv[0]));
        if (!script) return fail(script.message());
        plot_script = *script;
    }

    auto ref = read_input(cl->ref_file, cl->ref_format, cl->ref_times_file);
    if (!ref) return fail(ref.message());
    auto est = read_input(cl->est_file, cl->est_format, cl->est_times_file);
    if (!est) return fail(est.message());
    if (!cl->associate_set)
        cl->eval.associate_by =
            ref->has_stamps() && est->has_stamps() ? eval::AssociateBy::time : eval::AssociateBy::index;

    auto report = eval::evaluate(*ref, *est, cl->eval);
    if (!report) return fail(report.message());
    std::cout << "reference: " << cl->ref_file << " (" << format_name(cl->ref_format) << ")\n"
              << "estimate:  " << cl->est_file << " (" << format_name(cl->est_format) << ")\n"
              << eval::format_table(*report);

    if (!cl->json_file.empty()) {
        nlohmann::json j = eval::to_json(*report);
        j["reference_file"] = cl->ref_file;
        j["estimate_file"] = cl->est_file;
        std::ofstream out(cl->json_file);
        out << j.dump(2) << "\n";
        out.close();
        if (!out) return fail(cl->json_file + ": cannot write");
    }
    if (!cl->plot_file.empty()) {
        const std::string title = std::filesystem::path(cl->est_file).filename().string() + " vs " +
                                  std::filesystem::path(cl->ref_file).filename().string();
        if (Status s = eval::write_plot(*report, cl->plot_file, plot_script, title); !s) return fail(s.message());
    }
    return 0;
}
