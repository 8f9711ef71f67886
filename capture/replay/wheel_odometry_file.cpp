#include "capture/replay/wheel_odometry_file.hpp"

#include "capture/replay/text_lines.hpp"

namespace fs = std::filesystem;

namespace kuupvo::capture {

std::optional<fs::path> find_wheel_odometry(const fs::path& dataset) {
    std::error_code ec;
    const fs::path file = dataset / kWheelOdometryFileName;
    if (fs::is_directory(dataset, ec) && fs::is_regular_file(file, ec)) return file;
    return std::nullopt;
}

Result<std::vector<WheelOdometrySample>> read_wheel_odometry_file(const fs::path& file) {
    const std::string name = file.string();
    auto lines = replay::read_data_lines(name);
    if (!lines) return lines.error();
    std::vector<WheelOdometrySample> samples;
    std::vector<Timestamp> times;
    samples.reserve(lines->size());
    for (const auto& line : *lines) {
        const auto fields = replay::split_fields(line.text);
        double seconds = 0, distance = 0;
        if (fields.size() != 2 || !replay::parse_double(fields[0], seconds) ||
            !replay::parse_double(fields[1], distance)) {
            return replay::line_error(name, line, "expected '<timestamp [s]> <distance [m]>', got '" + line.text + "'");
        }
        samples.push_back(WheelOdometrySample{Timestamp::from_seconds(seconds), distance});
        times.push_back(samples.back().time);
    }
    if (samples.empty()) return make_error(name + ": no wheel-odometry readings");
    if (auto increasing = replay::check_increasing(name, *lines, times); !increasing) return increasing.error();
    return samples;
}

}  // namespace kuupvo::capture
