#pragma once
// CPU use and resident memory of this process, for kuupvo.status_t, read from /proc/self.
#include <cstdint>
#include <optional>
#include <string>

#include "common/result.hpp"
#include "common/timestamp.hpp"

namespace kuupvo::daemon {

/// User + system CPU time from the text of /proc/<pid>/stat (fields 14 and 15, in clock ticks).
Result<double> cpu_seconds_from_proc_stat(const std::string& text, long ticks_per_second);
/// Resident set size from the text of /proc/<pid>/statm (its second field, in pages).
Result<std::int64_t> rss_bytes_from_proc_statm(const std::string& text, long page_size);

struct ProcessUsage {
    double cpu_percent = 0;  ///< CPU time over the period as a share of one core [%]; 0 on the first sample
    std::int64_t rss_bytes = 0;
};

/// Samples /proc/self; each sample's CPU % covers the time since the previous one.
class ProcessStats {
public:
    /// `now` is any monotonic clock (the loop's); the period between two samples is taken from it.
    Result<ProcessUsage> sample(Timestamp now);

private:
    std::optional<Timestamp> last_time_;
    double last_cpu_seconds_ = 0;
};

/// What the whole process used over a run.
struct ProcessTotals {
    double wall_seconds = 0;          ///< the run's duration [s]
    double cpu_seconds = 0;           ///< user + system CPU time of the process over the run, all threads [s]
    std::int64_t peak_rss_bytes = 0;  ///< the largest resident set the process had [bytes]
};

/// The process's user + system CPU time since it started, all threads (getrusage) [s].
double process_cpu_seconds();
/// The largest resident set the process has had so far (getrusage) [bytes].
std::int64_t process_peak_rss_bytes();

}  // namespace kuupvo::daemon
