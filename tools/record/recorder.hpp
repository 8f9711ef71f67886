#pragma once
// kuupvo-record's loop: it follows kuupvod's frame ring read-only (ipc/frame_ring: it never holds the writer, and a
// frame it is too slow for is overwritten, counted and marked, never waited for) and the daemon's LCM messages, and
// writes both into a RecordingFolder. It waits for the ring to appear; a new daemon run (a restarted kuupvod) gets
// a folder of its own beside the first (OUT-2, OUT-3, ...), so that each folder is one run and replays as recorded.
// It stops at --duration, at --max-size (all folders together), or cleanly before the disk is full.
#include <cstdint>
#include <deque>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include <kuupvo/config_t.hpp>

#include "common/clock.hpp"
#include "common/result.hpp"
#include "ipc/frame_ring/frame_ring.hpp"
#include "ipc/lcm_subscriber/wheel_odometry_subscriber.hpp"
#include "tools/record/recording_folder.hpp"

namespace kuupvo::record {

struct RecorderOptions {
    std::string ring = "/kuupvo-frames";
    std::filesystem::path out;
    std::string lcm_url;       ///< empty: $LCM_DEFAULT_URL, else LCM's default
    std::uint32_t every = 1;   ///< record every Nth ring frame
    double max_size_gb = 0;    ///< stop when the recording reaches this many GB; 0: no limit
    double duration_s = 0;     ///< stop after this long from the first frame; 0: until stopped
    double min_free_mb = 500;  ///< refuse to start, or stop, when the disk has less free than this
    std::string channels = "VO_POSE|VO_STATUS|VO_SLIP|VO_FRAME_INPUTS|VO_CONFIG|WHEEL_ODOMETRY";  ///< LCM regex
    std::string config_channel = "VO_CONFIG";
    std::string wheel_channel = "WHEEL_ODOMETRY";
};

/// How a recording ended.
enum class RecordingEnd {
    stopped,   ///< a signal, --duration or --max-size
    disk_full  ///< the disk reached --min-free-mb (or a write found it full)
};

class Recorder {
public:
    /// Checks the options and the disk and opens LCM; nothing is written yet.
    static Result<std::unique_ptr<Recorder>> create(RecorderOptions options, Clock& clock);
    ~Recorder();

    /// Records until `stop()` says so or a limit is reached; an error for a failure that is not the disk's.
    Result<RecordingEnd> run(const std::function<bool()>& stop);

    std::uint64_t frames() const { return frames_total_; }
    std::uint64_t missing() const { return missing_total_; }

private:
    Recorder(RecorderOptions options, Clock& clock, std::unique_ptr<lcm::LCM> lcm)
        : options_(std::move(options)), clock_(clock), lcm_(std::move(lcm)) {}
    static void on_message(const lcm_recv_buf_t* buffer, const char* channel, void* self);
    Status handle_message(const lcm_recv_buf_t& buffer, const std::string& channel);
    /// Into the folder's LCM log, and what it means into the folder's files.
    Status add_message(const std::string& channel, const void* data, std::uint32_t size, std::int64_t utime);
    /// Opens the ring when it is there; false while it is not.
    bool follow_ring();
    Status start_folder();
    Status record(const Frame& frame, std::uint64_t ring_index, std::uint64_t skipped);
    bool disk_nearly_full(std::string* why) const;
    std::uint64_t bytes_total() const;

    RecorderOptions options_;
    Clock& clock_;
    std::unique_ptr<lcm::LCM> lcm_;
    lcm_subscription_t* subscription_ = nullptr;
    std::unique_ptr<ipc::FrameRingReader> ring_;
    std::uint64_t ring_generation_ = 0;
    std::uint64_t next_ring_index_ = 0;  ///< of ring_generation_: the next frame the recorder expects
    std::unique_ptr<RecordingFolder> folder_;
    int folders_started_ = 0;
    std::uint64_t bytes_of_closed_folders_ = 0;
    std::uint64_t frames_total_ = 0;
    std::uint64_t missing_total_ = 0;
    std::optional<WheelOdometrySample> last_wheel_;
    /// The last VO_CONFIG of a daemon run whose frames the recorder has not seen yet (it starts publishing as soon as
    /// its ring exists): written into that run's folder once it is made.
    std::optional<kuupvo::config_t> pending_config_;
    /// Wheel messages of the last seconds before there was a folder: the first frames' scale needs them.
    struct EarlyMessage {
        std::vector<std::uint8_t> data;
        std::int64_t utime = 0;
    };
    std::deque<EarlyMessage> early_wheels_;
    Status message_failure_;  ///< a write from the LCM callback that failed
};

}  // namespace kuupvo::record
