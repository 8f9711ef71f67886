#include "tools/record/recording_folder.hpp"

#include <cerrno>
#include <cinttypes>
#include <cstdio>
#include <cstring>

#include <fcntl.h>
#include <sys/uio.h>
#include <unistd.h>

#include <opencv2/imgproc.hpp>

#include "capture/replay/wheel_odometry_file.hpp"
#include "common/log.hpp"
#include "daemon/frame_inputs.hpp"

namespace fs = std::filesystem;

namespace kuupvo::record {
namespace {

std::string errno_text() { return std::strerror(errno); }

Result<AppendFile> open_append(const fs::path& file) {
    const int fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
    if (fd < 0) return make_error(file.string() + ": cannot open: " + errno_text());
    return AppendFile(fd);
}

/// Writes all of `parts` to `fd`; false with errno set when it could not.
bool write_all(int fd, std::initializer_list<std::pair<const void*, std::size_t>> parts) {
    iovec vectors[4];
    int count = 0;
    std::size_t total = 0;
    for (const auto& [data, size] : parts) {
        vectors[count++] = {const_cast<void*>(data), size};
        total += size;
    }
    const ssize_t written = ::writev(fd, vectors, count);
    if (written < 0) return false;
    if (static_cast<std::size_t>(written) != total) {
        errno = ENOSPC;  // a short write to a regular file: the disk is full
        return false;
    }
    return true;
}

std::string seconds_text(Timestamp t) {
    char text[40];
    std::snprintf(text, sizeof text, "%" PRId64 ".%09" PRId64, t.ns / 1'000'000'000, t.ns % 1'000'000'000);
    return text;
}

}  // namespace

AppendFile& AppendFile::operator=(AppendFile&& other) noexcept {
    if (this != &other) {
        if (fd_ >= 0) ::close(fd_);
        fd_ = std::exchange(other.fd_, -1);
    }
    return *this;
}

AppendFile::~AppendFile() {
    if (fd_ >= 0) ::close(fd_);
}

Result<std::unique_ptr<RecordingFolder>> RecordingFolder::create(const fs::path& path) {
    std::error_code ec;
    if (fs::exists(path, ec) && !(fs::is_directory(path, ec) && fs::is_empty(path, ec)))
        return make_error(path.string() + ": exists and is not an empty folder (a recording is never overwritten)");
    fs::create_directories(path / "image_0", ec);
    if (ec) return make_error(path.string() + ": cannot make the folder: " + ec.message());
    std::unique_ptr<RecordingFolder> folder(new RecordingFolder(path));
    auto times = open_append(path / "times.txt");
    if (!times) return times.error();
    folder->times_ = std::move(*times);
    auto index = open_append(path / "index.txt");
    if (!index) return index.error();
    folder->index_ = std::move(*index);
    auto wheels = open_append(path / capture::kWheelOdometryFileName);
    if (!wheels) return wheels.error();
    folder->wheels_ = std::move(*wheels);
    const fs::path lcm_log = path / daemon::kRecordingLcmLog;
    folder->lcm_log_ = std::make_unique<lcm::LogFile>(lcm_log.string(), "w");
    if (!folder->lcm_log_->good()) return make_error(lcm_log.string() + ": cannot write it");
    if (auto header = folder->append(folder->index_,
                                     "# ring_index sequence capture_time_ns written_time_ns file | missing "
                                     "first_ring_index count\n",
                                     "index.txt");
        !header)
        return header.error();
    return folder;
}

Status RecordingFolder::append(const AppendFile& file, const std::string& line, const char* name) {
    if (!write_all(file.fd(), {{line.data(), line.size()}}))
        return make_error((path_ / name).string() + ": cannot write: " + errno_text());
    bytes_ += line.size();
    return {};
}

Status RecordingFolder::add_frame(const Frame& frame, std::uint64_t ring_index) {
    const cv::Mat& image = frame.image;
    const bool grey = image.channels() == 1;
    char name[32];
    std::snprintf(name, sizeof name, "%08" PRIu64 ".%s", frames_, grey ? "pgm" : "ppm");
    const fs::path file = path_ / "image_0" / name;
    const fs::path partial = file.string() + ".partial";
    const std::string header = log::str(grey ? "P5\n" : "P6\n", image.cols, " ", image.rows, "\n255\n");
    cv::Mat pixels;
    if (grey) {
        pixels = image.isContinuous() ? image : image.clone();
    } else {
        cv::cvtColor(image, pixels, cv::COLOR_BGR2RGB);  // PPM holds RGB
    }
    {
        AppendFile out(::open(partial.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644));
        if (out.fd() < 0) return make_error(partial.string() + ": cannot create: " + errno_text());
        if (!write_all(out.fd(), {{header.data(), header.size()}, {pixels.data, pixels.total() * pixels.elemSize()}})) {
            const std::string why = errno_text();
            ::unlink(partial.c_str());
            return make_error(file.string() + ": cannot write: " + why);
        }
    }
    if (::rename(partial.c_str(), file.c_str()) != 0) {
        const std::string why = errno_text();
        ::unlink(partial.c_str());
        return make_error(file.string() + ": cannot rename into place: " + why);
    }
    bytes_ += header.size() + pixels.total() * pixels.elemSize();
    if (auto added = append(times_, seconds_text(frame.capture_time) + "\n", "times.txt"); !added) return added;
    const std::string line = log::str(ring_index, " ", frame.sequence, " ", frame.capture_time.ns, " ",
                                      frame.written_time.ns, " image_0/", name, "\n");
    if (auto added = append(index_, line, "index.txt"); !added) return added;
    ++frames_;
    return {};
}

Status RecordingFolder::mark_missing(std::uint64_t first, std::uint64_t count) {
    missing_ += count;
    if (auto marked = append(times_, log::str("# missing: ", count, " frame(s) of the ring from index ", first, "\n"),
                             "times.txt");
        !marked)
        return marked;
    return append(index_, log::str("missing ", first, " ", count, "\n"), "index.txt");
}

Status RecordingFolder::add_lcm_event(const std::string& channel, const void* data, std::uint32_t size,
                                      std::int64_t utime) {
    lcm::LogEvent event;
    event.eventnum = lcm_events_++;
    event.timestamp = utime;
    event.channel = channel;
    event.datalen = static_cast<std::int32_t>(size);
    event.data = const_cast<void*>(data);
    if (lcm_log_->writeEvent(&event) != 0 || std::fflush(lcm_log_->getFilePtr()) != 0)
        return make_error((path_ / daemon::kRecordingLcmLog).string() + ": cannot write: " + errno_text());
    bytes_ += channel.size() + size + 28;  // lcm-logger's event header
    return {};
}

Status RecordingFolder::add_wheel(const WheelOdometrySample& sample) {
    if (sample.time <= last_wheel_time_) return {};  // the file's times increase strictly; the LCM log has them all
    last_wheel_time_ = sample.time;
    char line[64];
    std::snprintf(line, sizeof line, "%s %.17g\n", seconds_text(sample.time).c_str(), sample.distance_m);
    return append(wheels_, line, capture::kWheelOdometryFileName);
}

Status RecordingFolder::replace_file(const std::string& name, const std::string& text) {
    const fs::path file = path_ / name;
    const fs::path partial = file.string() + ".partial";
    {
        AppendFile out(::open(partial.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644));
        if (out.fd() < 0) return make_error(partial.string() + ": cannot create: " + errno_text());
        if (!write_all(out.fd(), {{text.data(), text.size()}}) || ::fsync(out.fd()) != 0) {
            const std::string why = errno_text();
            ::unlink(partial.c_str());
            return make_error(file.string() + ": cannot write: " + why);
        }
    }
    if (::rename(partial.c_str(), file.c_str()) != 0)
        return make_error(file.string() + ": cannot rename: " + errno_text());
    bytes_ += text.size();
    return {};
}

Status RecordingFolder::set_config(const std::string& config_json, const std::string& camera_json) {
    if (config_json != config_json_) {
        if (auto written = replace_file(daemon::kRecordingConfig, config_json + "\n"); !written) return written;
        config_json_ = config_json;
    }
    if (camera_json != camera_json_) {
        if (auto written = replace_file("camera.json", camera_json + "\n"); !written) return written;
        camera_json_ = camera_json;
    }
    return {};
}

void RecordingFolder::sync() {
    for (const AppendFile* file : {&times_, &index_, &wheels_}) ::fdatasync(file->fd());
    ::fdatasync(fileno(lcm_log_->getFilePtr()));
}

}  // namespace kuupvo::record
