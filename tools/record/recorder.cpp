#include "tools/record/recorder.hpp"

#include <cerrno>
#include <cstring>

#include <sys/statvfs.h>

#include <kuupvo/config_t.hpp>
#include <kuupvo/wheel_odometry_t.hpp>

#include "common/log.hpp"
#include "ipc/lcm_publisher/lcm_publisher.hpp"

namespace fs = std::filesystem;

namespace kuupvo::record {
namespace {
constexpr const char* kLog = "record";
/// How often the recorder looks for a replaced ring and syncs its files.
constexpr double kHousekeepingS = 1.0;
/// A ring writer silent for this long is gone (kuupvod's capture thread beats every 0.2 s while it has no frame).
constexpr std::int64_t kWriterTimeoutNs = 1'000'000'000;
/// Wheel messages kept from before the daemon's ring appeared [us].
constexpr std::int64_t kEarlyWheelsUs = 2'000'000;
/// How long a waiting recorder sleeps between looks for the ring.
constexpr int kRingWaitMs = 100;
/// How long it waits for a frame before it handles LCM again.
constexpr int kFrameWaitMs = 5;

/// The free bytes of the disk that holds `path` (its nearest existing folder).
std::optional<double> free_bytes(fs::path path) {
    std::error_code ec;
    while (!path.empty() && !fs::exists(path, ec)) path = path.parent_path();
    if (path.empty()) path = ".";
    struct statvfs st {};
    if (::statvfs(path.c_str(), &st) != 0) return std::nullopt;
    return static_cast<double>(st.f_bavail) * static_cast<double>(st.f_frsize);
}
}  // namespace

Result<std::unique_ptr<Recorder>> Recorder::create(RecorderOptions options, Clock& clock) {
    if (options.out.empty()) return make_error("--out DIR is needed");
    if (const std::string problem = ipc::ring_name_problem(options.ring); !problem.empty())
        return make_error("--ring '" + options.ring + "' " + problem);
    if (options.every < 1) return make_error("--every must be at least 1");
    if (options.max_size_gb < 0 || options.duration_s < 0 || options.min_free_mb < 0)
        return make_error("--max-size, --duration and --min-free-mb cannot be negative");
    std::error_code ec;
    if (fs::exists(options.out, ec) && !(fs::is_directory(options.out, ec) && fs::is_empty(options.out, ec)))
        return make_error(options.out.string() +
                          ": exists and is not an empty folder (a recording is never overwritten)");
    const auto free = free_bytes(options.out);
    if (!free) return make_error(options.out.string() + ": cannot tell the free space of its disk");
    if (*free < options.min_free_mb * 1e6) {
        return make_error(log::str("the disk of ", options.out.string(), " has ", *free / 1e6,
                                   " MB free, less than --min-free-mb ", options.min_free_mb, ": not recording"));
    }
    const std::string url = ipc::resolve_lcm_url(options.lcm_url);
    auto lcm = std::make_unique<lcm::LCM>(url);
    if (!lcm->good()) return make_error("LCM: cannot open " + url);
    std::unique_ptr<Recorder> recorder(new Recorder(std::move(options), clock, std::move(lcm)));
    recorder->subscription_ = lcm_subscribe(recorder->lcm_->getUnderlyingLCM(), recorder->options_.channels.c_str(),
                                            &Recorder::on_message, recorder.get());
    if (!recorder->subscription_) return make_error("LCM: cannot subscribe to " + recorder->options_.channels);
    return recorder;
}

Recorder::~Recorder() {
    if (subscription_) lcm_unsubscribe(lcm_->getUnderlyingLCM(), subscription_);
}

void Recorder::on_message(const lcm_recv_buf_t* buffer, const char* channel, void* self) {
    auto& recorder = *static_cast<Recorder*>(self);
    if (auto handled = recorder.handle_message(*buffer, channel); !handled && recorder.message_failure_)
        recorder.message_failure_ = handled;
}

Status Recorder::handle_message(const lcm_recv_buf_t& buffer, const std::string& channel) {
    const auto size = static_cast<std::uint32_t>(buffer.data_size);
    if (channel == options_.config_channel) {
        kuupvo::config_t config;
        if (config.decode(buffer.data, 0, static_cast<int>(size)) != static_cast<int>(size)) return {};
        if (!folder_ || static_cast<std::uint64_t>(config.ring_generation) != ring_generation_) {
            pending_config_ = std::move(config);
            return {};
        }
        if (auto added = folder_->add_lcm_event(channel, buffer.data, size, buffer.recv_utime); !added) return added;
        return folder_->set_config(config.config_json, config.camera_json);
    }
    if (!folder_) {  // no daemon run yet: nothing to pair the messages with, but wheels come before the first frame
        if (channel == options_.wheel_channel) {
            const auto* bytes = static_cast<const std::uint8_t*>(buffer.data);
            early_wheels_.push_back({{bytes, bytes + size}, buffer.recv_utime});
            while (buffer.recv_utime - early_wheels_.front().utime > kEarlyWheelsUs) early_wheels_.pop_front();
        }
        return {};
    }
    return add_message(channel, buffer.data, size, buffer.recv_utime);
}

Status Recorder::add_message(const std::string& channel, const void* data, std::uint32_t size, std::int64_t utime) {
    if (auto added = folder_->add_lcm_event(channel, data, size, utime); !added) return added;
    if (channel == options_.wheel_channel) {
        kuupvo::wheel_odometry_t message;
        if (message.decode(data, 0, static_cast<int>(size)) != static_cast<int>(size)) return {};
        if (const auto sample = ipc::wheel_sample_from(message, last_wheel_)) {
            last_wheel_ = sample;
            return folder_->add_wheel(*sample);
        }
    }
    return {};
}

bool Recorder::follow_ring() {
    auto reader = ipc::FrameRingReader::open(options_.ring);
    if (!reader) return false;
    ring_ = std::move(*reader);
    ring_generation_ = 0;  // whatever run it holds is a new one for this recorder
    log::info(kLog, "reading the frame ring " + options_.ring);
    return true;
}

Status Recorder::start_folder() {
    if (folder_ && folder_->frames() == 0 && folder_->missing() == 0) return {};  // nothing in it yet: use it on
    if (folder_) {
        bytes_of_closed_folders_ += folder_->bytes();
        folder_->sync();
        log::info(kLog, log::str("kuupvod started again: ", folder_->path().string(), " holds ", folder_->frames(),
                                 " frames of its last run"));
    }
    ++folders_started_;
    const fs::path path =
        folders_started_ == 1 ? options_.out : fs::path(log::str(options_.out.string(), "-", folders_started_));
    auto folder = RecordingFolder::create(path);
    if (!folder) return folder.error();
    folder_ = std::move(*folder);
    last_wheel_.reset();
    log::info(kLog, "recording into " + path.string());
    return {};
}

std::uint64_t Recorder::bytes_total() const { return bytes_of_closed_folders_ + (folder_ ? folder_->bytes() : 0); }

bool Recorder::disk_nearly_full(std::string* why) const {
    const auto free = free_bytes(folder_ ? folder_->path() : options_.out);
    if (free && *free >= options_.min_free_mb * 1e6) return false;
    *why =
        log::str("the disk has ", free.value_or(0) / 1e6, " MB free, less than --min-free-mb ", options_.min_free_mb);
    return true;
}

Status Recorder::record(const Frame& frame, std::uint64_t ring_index, std::uint64_t skipped) {
    if (skipped > 0) {
        if (auto marked = folder_->mark_missing(ring_index - skipped, skipped); !marked) return marked;
        missing_total_ += skipped;
    }
    if (ring_index % options_.every != 0) return {};
    if (auto added = folder_->add_frame(frame, ring_index); !added) return added;
    ++frames_total_;
    return {};
}

Result<RecordingEnd> Recorder::run(const std::function<bool()>& stop) {
    bool told_waiting = false;
    std::optional<Timestamp> first_frame;
    Timestamp last_housekeeping = clock_.now();
    Frame frame;
    const auto finish = [&](RecordingEnd end, const std::string& why) -> Result<RecordingEnd> {
        if (folder_) folder_->sync();
        log::info(kLog, log::str("stopped (", why, "): ", frames_total_, " frames recorded, ", missing_total_,
                                 " missed, ", bytes_total() / 1e6, " MB in ", folders_started_, " folder(s)"));
        return end;
    };
    while (!stop()) {
        if (!message_failure_) {
            std::string why;
            if (disk_nearly_full(&why)) return finish(RecordingEnd::disk_full, message_failure_.message() + "; " + why);
            return message_failure_.error();
        }
        if (!ring_ && !follow_ring()) {
            if (!told_waiting)
                log::info(kLog, "waiting for the frame ring " + options_.ring + " (is kuupvod running?)");
            told_waiting = true;
            lcm_->handleTimeout(kRingWaitMs);
            continue;
        }
        // A ring left by a kuupvod that is gone holds an old run: wait for the next writer instead.
        if (!ring_->writer_alive(clock_.now().ns, kWriterTimeoutNs)) {
            lcm_->handleTimeout(kRingWaitMs);
            if (ring_->replaced()) ring_.reset();
            continue;
        }
        if (const std::uint64_t generation = ring_->generation(); generation != ring_generation_) {
            if (auto started = start_folder(); !started) return started.error();
            ring_generation_ = generation;
            next_ring_index_ = 0;
            for (const EarlyMessage& early : early_wheels_) {
                const auto size = static_cast<std::uint32_t>(early.data.size());
                if (auto added = add_message(options_.wheel_channel, early.data.data(), size, early.utime); !added)
                    return added.error();
            }
            early_wheels_.clear();
            if (pending_config_ && static_cast<std::uint64_t>(pending_config_->ring_generation) == generation) {
                if (auto set = folder_->set_config(pending_config_->config_json, pending_config_->camera_json); !set)
                    return set.error();
                pending_config_.reset();
            }
        }
        const Timestamp now = clock_.now();
        if (seconds_between(now, last_housekeeping) >= kHousekeepingS) {
            last_housekeeping = now;
            folder_->sync();
            if (ring_->replaced()) {  // a new kuupvod made a new ring: follow it
                ring_.reset();
                told_waiting = false;
                continue;
            }
        }
        std::uint64_t skipped = 0;
        if (ring_->read_next(frame, &skipped) == ipc::FrameRingReader::Read::frame) {
            const std::uint64_t ring_index = next_ring_index_ + skipped;
            next_ring_index_ = ring_index + 1;
            if (!first_frame) first_frame = now;
            std::string why;
            if (disk_nearly_full(&why)) return finish(RecordingEnd::disk_full, why);
            if (auto recorded = record(frame, ring_index, skipped); !recorded) {
                if (disk_nearly_full(&why) || recorded.message().find(std::strerror(ENOSPC)) != std::string::npos)
                    return finish(RecordingEnd::disk_full, recorded.message());
                return recorded.error();
            }
            if (options_.max_size_gb > 0 && static_cast<double>(bytes_total()) >= options_.max_size_gb * 1e9)
                return finish(RecordingEnd::stopped, log::str("--max-size ", options_.max_size_gb, " GB reached"));
            if (options_.duration_s > 0 && seconds_between(now, *first_frame) >= options_.duration_s)
                return finish(RecordingEnd::stopped, log::str("--duration ", options_.duration_s, " s reached"));
            while (lcm_->handleTimeout(0) > 0) {
            }
        } else {
            lcm_->handleTimeout(kFrameWaitMs);
        }
    }
    return finish(RecordingEnd::stopped, "signal");
}

}  // namespace kuupvo::record
