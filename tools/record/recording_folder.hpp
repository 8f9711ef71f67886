#pragma once
// One recording of kuupvo-record: a folder in kuupvo's own replay layout (the one kuupvo-synth writes, so that
// `kuupvod --replay DIR` reads it) plus what an exact replay needs:
//
//   image_0/00000000.pgm ...  the frames, lossless (PGM for grey, PPM for colour: raw pixels behind a short header)
//   times.txt                 capture time of each image [s, 9 decimals], one line per image; a gap the recorder
//                             missed is a "# missing ..." comment line where it happened
//   index.txt                 per image: ring index, source sequence, capture and ring-write times [ns], file;
//                             "missing FIRST COUNT" lines for the ring frames that were not recorded
//   camera.json, kuupvod.json the calibration in use and the effective config of the running kuupvod (VO_CONFIG)
//   wheel_odometry.txt        WHEEL_ODOMETRY as "time [s] distance [m]" lines
//   vo.lcmlog                 the daemon's LCM messages and the wheel readings, in lcm-logger's format
//
// Crash-safe: an image is written under a temporary name and renamed, then its lines are appended with one write
// each, so a kill leaves every listed image whole; nothing is rewritten at the end. The files are synced to disk
// once a second, so a power loss costs the last second at most.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <utility>

#include <lcm/lcm-cpp.hpp>

#include "common/frame.hpp"
#include "common/result.hpp"
#include "common/wheel_odometry.hpp"

namespace kuupvo::record {

/// A file opened for appending, closed on destruction.
class AppendFile {
public:
    AppendFile() = default;
    explicit AppendFile(int fd) : fd_(fd) {}
    AppendFile(AppendFile&& other) noexcept : fd_(std::exchange(other.fd_, -1)) {}
    AppendFile& operator=(AppendFile&& other) noexcept;
    AppendFile(const AppendFile&) = delete;
    AppendFile& operator=(const AppendFile&) = delete;
    ~AppendFile();
    int fd() const { return fd_; }

private:
    int fd_ = -1;
};

class RecordingFolder {
public:
    /// Makes `path` (which must not exist, or be an empty folder) and its files.
    static Result<std::unique_ptr<RecordingFolder>> create(const std::filesystem::path& path);

    Status add_frame(const Frame& frame, std::uint64_t ring_index);
    /// Ring frames [first, first + count) were not recorded.
    Status mark_missing(std::uint64_t first, std::uint64_t count);
    Status add_lcm_event(const std::string& channel, const void* data, std::uint32_t size, std::int64_t utime);
    Status add_wheel(const WheelOdometrySample& sample);
    /// The daemon's kuupvo.config_t: written as kuupvod.json and camera.json (replaced when it changes).
    Status set_config(const std::string& config_json, const std::string& camera_json);
    /// Syncs what was written to disk.
    void sync();

    const std::filesystem::path& path() const { return path_; }
    std::uint64_t frames() const { return frames_; }
    std::uint64_t missing() const { return missing_; }
    std::uint64_t bytes() const { return bytes_; }
    bool has_config() const { return !config_json_.empty(); }

private:
    explicit RecordingFolder(std::filesystem::path path) : path_(std::move(path)) {}
    Status append(const AppendFile& file, const std::string& line, const char* name);
    Status replace_file(const std::string& name, const std::string& text);

    std::filesystem::path path_;
    AppendFile times_;
    AppendFile index_;
    AppendFile wheels_;
    std::unique_ptr<lcm::LogFile> lcm_log_;
    std::uint64_t frames_ = 0;
    std::uint64_t missing_ = 0;
    std::uint64_t bytes_ = 0;
    std::int64_t lcm_events_ = 0;
    Timestamp last_wheel_time_{-1};
    std::string config_json_;
    std::string camera_json_;
};

}  // namespace kuupvo::record
