#include "capture/replay/text_lines.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>

namespace kuupvo::capture::replay {

Result<std::vector<TextLine>> read_data_lines(const std::string& file) {
    std::ifstream in(file);
    if (!in) return make_error(file + ": cannot open");
    std::vector<TextLine> lines;
    std::string text;
    for (std::size_t number = 1; std::getline(in, text); ++number) {
        if (!text.empty() && text.back() == '\r') text.pop_back();  // files written on Windows
        const auto first = text.find_first_not_of(" \t");
        if (first == std::string::npos || text[first] == '#') continue;
        lines.push_back(TextLine{number, text});
    }
    if (in.bad()) return make_error(file + ": read error");
    return lines;
}

std::vector<std::string> split_fields(const std::string& text) {
    std::vector<std::string> fields;
    std::string current;
    for (const char c : text) {
        if (c == ' ' || c == '\t' || c == ',') {
            if (!current.empty()) fields.push_back(current);
            current.clear();
        } else {
            current += c;
        }
    }
    if (!current.empty()) fields.push_back(current);
    return fields;
}

bool parse_double(const std::string& field, double& out) {
    if (field.empty()) return false;
    char* end = nullptr;
    errno = 0;
    const double value = std::strtod(field.c_str(), &end);
    if (errno == ERANGE || end != field.c_str() + field.size() || !std::isfinite(value)) return false;
    out = value;
    return true;
}

bool parse_int64(const std::string& field, std::int64_t& out) {
    if (field.empty()) return false;
    char* end = nullptr;
    errno = 0;
    const long long value = std::strtoll(field.c_str(), &end, 10);
    if (errno == ERANGE || end != field.c_str() + field.size()) return false;
    out = value;
    return true;
}

Error line_error(const std::string& file, const TextLine& line, const std::string& message) {
    return make_error(file + ":" + std::to_string(line.number) + ": " + message);
}

Result<std::vector<Timestamp>> read_times_file(const std::string& file, std::size_t field) {
    auto lines = read_data_lines(file);
    if (!lines) return lines.error();
    std::vector<Timestamp> times;
    times.reserve(lines->size());
    for (const auto& line : *lines) {
        const auto fields = split_fields(line.text);
        double seconds = 0;
        if (fields.size() <= field || !parse_double(fields[field], seconds)) {
            return line_error(file, line,
                              "expected a time in seconds as field " + std::to_string(field + 1) + ", got '" +
                                  line.text + "'");
        }
        times.push_back(Timestamp::from_seconds(seconds));
    }
    if (times.empty()) return make_error(file + ": no timestamps");
    if (auto increasing = check_increasing(file, *lines, times); !increasing) return increasing.error();
    return times;
}

Status check_increasing(const std::string& file, const std::vector<TextLine>& lines,
                        const std::vector<Timestamp>& times) {
    for (std::size_t i = 1; i < times.size(); ++i) {
        if (times[i] <= times[i - 1]) {
            return line_error(file, lines[i],
                              "time does not increase (previous line " + std::to_string(lines[i - 1].number) + ")");
        }
    }
    return {};
}

}  // namespace kuupvo::capture::replay
