#include "daemon/process_stats.hpp"

#include <fstream>
#include <sstream>

#include <sys/resource.h>
#include <unistd.h>

namespace kuupvo::daemon {

namespace {
Result<std::string> read_proc_file(const std::string& file) {
    std::ifstream in(file);
    if (!in) return make_error(file + ": cannot be read");
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
}

rusage own_usage() {
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);  // cannot fail for RUSAGE_SELF with a valid pointer
    return usage;
}
}  // namespace

Result<double> cpu_seconds_from_proc_stat(const std::string& text, long ticks_per_second) {
    // The second field (the command name) is in parentheses and may itself hold spaces and ')', so the fields are
    // counted from the last ')'. After it come field 3 (state) onwards; utime and stime are fields 14 and 15.
    const auto close = text.rfind(')');
    if (close == std::string::npos || ticks_per_second <= 0) return make_error("/proc/self/stat: unexpected format");
    std::istringstream fields(text.substr(close + 1));
    std::string skipped;
    for (int field = 3; field <= 13; ++field) fields >> skipped;
    unsigned long long user_ticks = 0;
    unsigned long long system_ticks = 0;
    if (!(fields >> user_ticks >> system_ticks)) return make_error("/proc/self/stat: no utime/stime fields");
    return static_cast<double>(user_ticks + system_ticks) / static_cast<double>(ticks_per_second);
}

Result<std::int64_t> rss_bytes_from_proc_statm(const std::string& text, long page_size) {
    std::istringstream fields(text);
    long long size_pages = 0;
    long long resident_pages = 0;
    if (!(fields >> size_pages >> resident_pages) || resident_pages < 0 || page_size <= 0)
        return make_error("/proc/self/statm: unexpected format");
    return static_cast<std::int64_t>(resident_pages) * page_size;
}

Result<ProcessUsage> ProcessStats::sample(Timestamp now) {
    auto stat = read_proc_file("/proc/self/stat");
    if (!stat) return stat.error();
    auto statm = read_proc_file("/proc/self/statm");
    if (!statm) return statm.error();
    auto cpu_seconds = cpu_seconds_from_proc_stat(*stat, sysconf(_SC_CLK_TCK));
    if (!cpu_seconds) return cpu_seconds.error();
    auto rss = rss_bytes_from_proc_statm(*statm, sysconf(_SC_PAGESIZE));
    if (!rss) return rss.error();

    ProcessUsage usage;
    usage.rss_bytes = *rss;
    if (last_time_ && now > *last_time_) {
        usage.cpu_percent = 100.0 * (*cpu_seconds - last_cpu_seconds_) / seconds_between(now, *last_time_);
    }
    last_time_ = now;
    last_cpu_seconds_ = *cpu_seconds;
    return usage;
}

double process_cpu_seconds() {
    const rusage usage = own_usage();
    const auto seconds = [](const timeval& t) {
        return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec);
    };
    return seconds(usage.ru_utime) + seconds(usage.ru_stime);
}

std::int64_t process_peak_rss_bytes() {
    return static_cast<std::int64_t>(own_usage().ru_maxrss) * 1024;  // Linux counts it in KiB
}

}  // namespace kuupvo::daemon
