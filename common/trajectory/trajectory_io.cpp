#include "common/trajectory/trajectory_io.hpp"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <vector>

#include "common/log.hpp"

namespace kuupvo {
namespace {

// A quaternion or rotation block this far from unit length / orthonormal is a column mix-up, not rounding.
constexpr double kUnitTolerance = 1e-2;

struct Line {
    int number = 0;  // 1-based, as an editor shows it
    std::string text;
};

std::string where(const std::string& file, int line) { return log::str(file, ":", line, ": "); }

bool is_blank_or_comment(const std::string& text) {
    const std::size_t first = text.find_first_not_of(" \t\r");
    return first == std::string::npos || text[first] == '#';
}

/// The data lines of a text file (blank and '#' lines dropped), or an error when it cannot be read or has none.
Result<std::vector<Line>> data_lines(const std::string& file) {
    std::ifstream in(file);
    if (!in) return make_error(file + ": cannot open");
    std::vector<Line> lines;
    std::string text;
    for (int number = 1; std::getline(in, text); ++number)
        if (!is_blank_or_comment(text)) lines.push_back({number, text});
    if (in.bad()) return make_error(file + ": read error");
    if (lines.empty()) return make_error(file + ": no data lines (empty file?)");
    return lines;
}

std::vector<std::string_view> split(std::string_view text, bool comma_separated) {
    std::vector<std::string_view> fields;
    const char* separators = comma_separated ? "," : " \t\r";
    std::size_t pos = 0;
    while (pos <= text.size()) {
        if (!comma_separated) {
            pos = text.find_first_not_of(separators, pos);
            if (pos == std::string_view::npos) break;
        }
        std::size_t end = text.find_first_of(separators, pos);
        if (end == std::string_view::npos) end = text.size();
        std::string_view field = text.substr(pos, end - pos);
        if (comma_separated) {  // csv fields may carry spaces around the value
            const std::size_t a = field.find_first_not_of(" \t\r");
            const std::size_t b = field.find_last_not_of(" \t\r");
            field = a == std::string_view::npos ? std::string_view{} : field.substr(a, b - a + 1);
        }
        fields.push_back(field);
        pos = end + 1;
    }
    return fields;
}

template <class T>
Status parse_number(std::string_view field, T& out, const std::string& at, int column) {
    std::string_view digits = field;
    if (!digits.empty() && digits.front() == '+') digits.remove_prefix(1);
    const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), out);
    if (ec != std::errc() || end != digits.data() + digits.size() || digits.empty())
        return make_error(log::str(at, "column ", column, ": '", field, "' is not a number"));
    if constexpr (std::is_floating_point_v<T>) {
        if (!std::isfinite(out)) return make_error(log::str(at, "column ", column, ": '", field, "' is not finite"));
    }
    return {};
}

/// Seconds to the nanosecond: a plain decimal ("1403715273.262142976") is converted exactly, as double would lose
/// the nanoseconds of an epoch time; anything else (exponent notation) goes through double.
Status parse_seconds(std::string_view field, Timestamp& out, const std::string& at, int column) {
    std::string_view text = field;
    const bool negative = !text.empty() && text.front() == '-';
    if (negative || (!text.empty() && text.front() == '+')) text.remove_prefix(1);
    const std::size_t dot = text.find('.');
    const std::string_view whole = text.substr(0, dot);
    const std::string_view fraction = dot == std::string_view::npos ? std::string_view{} : text.substr(dot + 1);
    const auto all_digits = [](std::string_view s) {
        return s.find_first_not_of("0123456789") == std::string_view::npos;
    };
    constexpr std::int64_t kMaxWholeSeconds = 9223372035;  // so that the nanoseconds fit an int64
    const bool plain_decimal = !whole.empty() && whole.size() <= 10 && all_digits(whole) && all_digits(fraction);
    std::int64_t ns = 0;
    if (plain_decimal)
        for (char c : whole) ns = ns * 10 + (c - '0');
    if (plain_decimal && ns <= kMaxWholeSeconds) {
        for (std::size_t i = 0; i < 9; ++i) ns = ns * 10 + (i < fraction.size() ? fraction[i] - '0' : 0);
        if (fraction.size() > 9 && fraction[9] >= '5') ++ns;
        out = Timestamp::from_ns(negative ? -ns : ns);
        return {};
    }
    double seconds = 0;
    if (Status s = parse_number(field, seconds, at, column); !s) return s;
    out = Timestamp::from_seconds(seconds);
    return {};
}

/// Parses every field of a line as a double; the line must have one of `allowed_counts` columns.
Result<std::vector<double>> parse_doubles(const Line& line, const std::string& file, bool comma_separated,
                                          std::initializer_list<std::size_t> allowed_counts, std::string_view layout) {
    const std::string at = where(file, line.number);
    const std::vector<std::string_view> fields = split(line.text, comma_separated);
    bool count_ok = false;
    for (std::size_t n : allowed_counts) count_ok = count_ok || fields.size() == n;
    if (!count_ok) return make_error(log::str(at, fields.size(), " columns, expected ", layout));
    std::vector<double> values(fields.size());
    for (std::size_t i = 0; i < fields.size(); ++i)
        if (Status s = parse_number(fields[i], values[i], at, static_cast<int>(i + 1)); !s) return s.error();
    return values;
}

Result<Pose> pose_from_quaternion(const std::string& at, const Eigen::Vector3d& p, double qw, double qx, double qy,
                                  double qz) {
    const Eigen::Quaterniond q(qw, qx, qy, qz);
    if (std::abs(q.norm() - 1.0) > kUnitTolerance)
        return make_error(log::str(at, "quaternion has norm ", q.norm(), ", expected 1"));
    return Pose(q, p);
}

Status check_order(const Trajectory& trajectory, const std::string& at) {
    const std::size_t n = trajectory.stamps.size();
    if (n >= 2 && trajectory.stamps[n - 1] < trajectory.stamps[n - 2])
        return make_error(log::str(at, "time ", trajectory.stamps[n - 1].seconds(), " s is before the previous ",
                                   trajectory.stamps[n - 2].seconds(), " s (timestamps must not decrease)"));
    return {};
}

Result<std::vector<Timestamp>> read_times(const std::string& file) {
    auto lines = data_lines(file);
    if (!lines) return lines.error();
    std::vector<Timestamp> stamps;
    for (const Line& line : *lines) {
        const std::string at = where(file, line.number);
        const std::vector<std::string_view> fields = split(line.text, false);
        if (fields.size() != 1)
            return make_error(log::str(at, fields.size(), " columns, expected 1 (time in seconds)"));
        Timestamp t;
        if (Status s = parse_seconds(fields[0], t, at, 1); !s) return s.error();
        stamps.push_back(t);
        if (stamps.size() >= 2 && stamps.back() < stamps[stamps.size() - 2])
            return make_error(where(file, line.number) + "time is before the previous one (times must not decrease)");
    }
    return stamps;
}

/// Opens `file` for writing after checking the trajectory; the stream reports failures at close.
Result<std::ofstream> open_for_writing(const std::string& file, const Trajectory& trajectory, bool need_stamps) {
    if (Status s = validate(trajectory, file); !s) return s.error();
    if (need_stamps && !trajectory.has_stamps()) return make_error(file + ": this format needs a time per pose");
    std::ofstream out(file);
    if (!out) return make_error(file + ": cannot open for writing");
    return out;
}

Status finish(std::ofstream& out, const std::string& file) {
    out.close();
    if (!out) return make_error(file + ": write failed");
    return {};
}

/// Seconds with nanosecond resolution, exactly as stored.
std::string seconds_text(Timestamp t) {
    const std::int64_t whole = t.ns / 1000000000, frac = t.ns % 1000000000;
    char buffer[48];
    if (t.ns < 0 && frac != 0)
        std::snprintf(buffer, sizeof buffer, "-%lld.%09lld", static_cast<long long>(-(whole)),
                      static_cast<long long>(-frac));
    else
        std::snprintf(buffer, sizeof buffer, "%lld.%09lld", static_cast<long long>(whole),
                      static_cast<long long>(frac < 0 ? -frac : frac));
    return buffer;
}

}  // namespace

std::string_view format_name(TrajectoryFormat format) {
    switch (format) {
        case TrajectoryFormat::tum: return "tum";
        case TrajectoryFormat::kitti: return "kitti";
        case TrajectoryFormat::euroc: return "euroc";
    }
    return "?";
}

std::optional<TrajectoryFormat> parse_format(std::string_view name) {
    for (TrajectoryFormat f : {TrajectoryFormat::tum, TrajectoryFormat::kitti, TrajectoryFormat::euroc})
        if (format_name(f) == name) return f;
    return std::nullopt;
}

Result<Trajectory> read_tum(const std::string& file) {
    auto lines = data_lines(file);
    if (!lines) return lines.error();
    Trajectory trajectory;
    for (const Line& line : *lines) {
        const std::string at = where(file, line.number);
        auto v = parse_doubles(line, file, false, {8}, "8 (t tx ty tz qx qy qz qw)");
        if (!v) return v.error();
        const std::vector<double>& x = *v;
        auto pose = pose_from_quaternion(at, {x[1], x[2], x[3]}, x[7], x[4], x[5], x[6]);
        if (!pose) return pose.error();
        trajectory.poses.push_back(*pose);
        Timestamp t;
        if (Status s = parse_seconds(split(line.text, false)[0], t, at, 1); !s) return s.error();
        trajectory.stamps.push_back(t);
        if (Status s = check_order(trajectory, at); !s) return s.error();
    }
    return trajectory;
}

Result<Trajectory> read_kitti(const std::string& poses_file, const std::string& times_file) {
    auto lines = data_lines(poses_file);
    if (!lines) return lines.error();
    Trajectory trajectory;
    for (const Line& line : *lines) {
        const std::string at = where(poses_file, line.number);
        auto v = parse_doubles(line, poses_file, false, {12}, "12 (3x4 matrix [R|t] row by row)");
        if (!v) return v.error();
        const Eigen::Matrix<double, 3, 4, Eigen::RowMajor> Rt(v->data());
        const Eigen::Matrix3d R = Rt.leftCols<3>();
        const double orthonormality_error = (R * R.transpose() - Eigen::Matrix3d::Identity()).norm();
        if (orthonormality_error > kUnitTolerance || R.determinant() <= 0)
            return make_error(log::str(at, "the 3x3 block is not a rotation (|R R^T - I| = ", orthonormality_error,
                                       ", det = ", R.determinant(), ")"));
        trajectory.poses.push_back(Pose::from_matrix(Rt));
    }
    if (!times_file.empty()) {
        auto stamps = read_times(times_file);
        if (!stamps) return stamps.error();
        if (stamps->size() != trajectory.size())
            return make_error(log::str(times_file, ": ", stamps->size(), " times for the ", trajectory.size(),
                                       " poses of ", poses_file));
        trajectory.stamps = std::move(*stamps);
    }
    return trajectory;
}

Result<Trajectory> read_euroc_csv(const std::string& file) {
    auto lines = data_lines(file);
    if (!lines) return lines.error();
    Trajectory trajectory;
    for (const Line& line : *lines) {
        const std::string at = where(file, line.number);
        const std::vector<std::string_view> fields = split(line.text, true);
        if (fields.size() != 8 && fields.size() != 17)
            return make_error(log::str(at, fields.size(),
                                       " columns, expected 8 (t[ns], px, py, pz, qw, qx, qy, qz) or 17 (the same, "
                                       "then velocity and biases)"));
        std::int64_t ns = 0;
        if (Status s = parse_number(fields[0], ns, at, 1); !s) return s.error();
        double x[8];
        for (int i = 1; i < 8; ++i)
            if (Status s = parse_number(fields[i], x[i], at, i + 1); !s) return s.error();
        for (std::size_t i = 8; i < fields.size(); ++i) {  // velocity and biases: unused, but must be numbers
            double unused = 0;
            if (Status s = parse_number(fields[i], unused, at, static_cast<int>(i + 1)); !s) return s.error();
        }
        auto pose = pose_from_quaternion(at, {x[1], x[2], x[3]}, x[4], x[5], x[6], x[7]);
        if (!pose) return pose.error();
        trajectory.poses.push_back(*pose);
        trajectory.stamps.push_back(Timestamp::from_ns(ns));
        if (Status s = check_order(trajectory, at); !s) return s.error();
    }
    return trajectory;
}

Result<Trajectory> read_trajectory(const std::string& file, TrajectoryFormat format) {
    switch (format) {
        case TrajectoryFormat::tum: return read_tum(file);
        case TrajectoryFormat::kitti: return read_kitti(file);
        case TrajectoryFormat::euroc: return read_euroc_csv(file);
    }
    return make_error(file + ": unknown trajectory format");
}

std::string_view trajectory_header(TrajectoryFormat format) {
    switch (format) {
        case TrajectoryFormat::tum: return "# timestamp tx ty tz qx qy qz qw\n";
        case TrajectoryFormat::kitti: return "";
        case TrajectoryFormat::euroc: return "#timestamp [ns],p_x [m],p_y [m],p_z [m],q_w [],q_x [],q_y [],q_z []\n";
    }
    return "";
}

std::string trajectory_line(TrajectoryFormat format, Timestamp stamp, const Pose& T_w_b) {
    std::ostringstream out;
    out.precision(17);
    const Eigen::Vector3d& p = T_w_b.translation();
    const Eigen::Quaterniond& q = T_w_b.rotation();
    switch (format) {
        case TrajectoryFormat::tum:
            out << seconds_text(stamp) << ' ' << p.x() << ' ' << p.y() << ' ' << p.z() << ' ' << q.x() << ' ' << q.y()
                << ' ' << q.z() << ' ' << q.w() << '\n';
            break;
        case TrajectoryFormat::kitti: {
            const Eigen::Matrix<double, 3, 4> Rt = T_w_b.matrix3x4();
            for (int r = 0; r < 3; ++r)
                for (int c = 0; c < 4; ++c) out << Rt(r, c) << (r == 2 && c == 3 ? '\n' : ' ');
            break;
        }
        case TrajectoryFormat::euroc:
            out << stamp.ns << ',' << p.x() << ',' << p.y() << ',' << p.z() << ',' << q.w() << ',' << q.x() << ','
                << q.y() << ',' << q.z() << '\n';
            break;
    }
    return out.str();
}

namespace {
Status write_lines(const std::string& file, const Trajectory& trajectory, TrajectoryFormat format, bool needs_stamps) {
    auto out = open_for_writing(file, trajectory, needs_stamps);
    if (!out) return out.error();
    *out << trajectory_header(format);
    for (std::size_t i = 0; i < trajectory.size(); ++i) {
        const Timestamp stamp = i < trajectory.stamps.size() ? trajectory.stamps[i] : Timestamp{};
        *out << trajectory_line(format, stamp, trajectory.poses[i]);
    }
    return finish(*out, file);
}
}  // namespace

Status write_tum(const std::string& file, const Trajectory& trajectory) {
    return write_lines(file, trajectory, TrajectoryFormat::tum, true);
}

Status write_kitti(const std::string& poses_file, const Trajectory& trajectory, const std::string& times_file) {
    if (Status s = write_lines(poses_file, trajectory, TrajectoryFormat::kitti, !times_file.empty()); !s) return s;
    if (times_file.empty()) return {};
    std::ofstream times(times_file);
    if (!times) return make_error(times_file + ": cannot open for writing");
    for (Timestamp t : trajectory.stamps) times << seconds_text(t) << '\n';
    return finish(times, times_file);
}

Status write_euroc_csv(const std::string& file, const Trajectory& trajectory) {
    return write_lines(file, trajectory, TrajectoryFormat::euroc, true);
}

}  // namespace kuupvo
