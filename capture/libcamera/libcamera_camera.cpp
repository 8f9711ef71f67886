#include "capture/libcamera/libcamera_camera.hpp"

#include <kuupvo/build_features.hpp>

#if KUUPVO_HAVE_LIBCAMERA
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <mutex>
#include <type_traits>
#include <vector>

#include <sys/mman.h>

#include <libcamera/camera.h>
#include <libcamera/camera_manager.h>
#include <libcamera/control_ids.h>
#include <libcamera/formats.h>
#include <libcamera/framebuffer_allocator.h>
#include <libcamera/request.h>
#include <libcamera/stream.h>
#include <libcamera/version.h>

#include "capture/live/newest_buffer_picker.hpp"
#include "capture/live/pixel_format.hpp"
#include "common/log.hpp"
#endif

namespace kuupvo::capture {

#if KUUPVO_HAVE_LIBCAMERA
namespace {

namespace lc = libcamera;
constexpr const char* kLog = "libcamera";

struct GreyFriendlyFormat {
    lc::PixelFormat libcamera_format;
    PixelFormat format;
};

/// The formats whose first plane gives grey directly or after taking every second byte, the cheapest first.
const std::array<GreyFriendlyFormat, 5> kGreyFriendlyFormats{{
    {lc::formats::R8, PixelFormat::grey},
    {lc::formats::NV12, PixelFormat::nv12},
    {lc::formats::YUV420, PixelFormat::yuv420},
    {lc::formats::YUYV, PixelFormat::yuyv},
    {lc::formats::UYVY, PixelFormat::uyvy},
}};

// The oldest libcamera this file builds against is upstream's master of 2021-12-04 (SharedFD::get); the newest
// checked is 0.7.2 (tools/build/check-libcamera-api.sh compiles this file against each release's headers).
template <typename Plane>
concept MappablePlane = requires(const Plane& plane) {
    plane.fd.get();
    plane.offset;
};
static_assert(MappablePlane<lc::FrameBuffer::Plane>,
              "libcamera is older than this code supports (2021-12-04 on: FrameBuffer::Plane with a SharedFD and an "
              "offset)");

/// The request's SensorTimestamp in ns, 0 when the pipeline set none. ControlList::get returns a std::optional from
/// libcamera 0.0.1 on and the value itself (0 when unset) in the snapshots before, as Ubuntu 22.04 ships one.
template <typename Metadata>
std::int64_t sensor_timestamp_ns(const Metadata& metadata) {
    const auto value = metadata.get(lc::controls::SensorTimestamp);
    if constexpr (std::is_integral_v<std::remove_const_t<decltype(value)>>) {
        return value;
    } else {
        return value.value_or(0);
    }
}

/// The first plane of one FrameBuffer, mapped for reading.
class MappedPlane {
public:
    MappedPlane(void* base, std::size_t length, std::size_t offset) : base_(base), length_(length), offset_(offset) {}
    ~MappedPlane() {
        if (base_ != MAP_FAILED) munmap(base_, length_);
    }
    MappedPlane(MappedPlane&& other) noexcept : base_(other.base_), length_(other.length_), offset_(other.offset_) {
        other.base_ = MAP_FAILED;
    }
    MappedPlane(const MappedPlane&) = delete;
    MappedPlane& operator=(const MappedPlane&) = delete;
    MappedPlane& operator=(MappedPlane&&) = delete;
    std::span<const std::uint8_t> bytes(std::size_t used) const {
        return {static_cast<const std::uint8_t*>(base_) + offset_, std::min(used, length_ - offset_)};
    }

private:
    void* base_;
    std::size_t length_;
    std::size_t offset_;
};

class LibcameraSession final : public CameraSession {
public:
    ~LibcameraSession() override;
    Status start(const CaptureConfig& config);
    Result<bool> wait_frame(int timeout_ms, Frame& frame, FrameSourceCounters& counters) override;

private:
    void on_request_completed(lc::Request* request);  // on libcamera's thread
    void on_disconnected();                           // on libcamera's thread
    Status choose_format(lc::StreamConfiguration& stream, const CaptureConfig& config);
    lc::ControlList start_controls(const CaptureConfig& config) const;
    Status requeue(lc::Request* request);

    std::unique_ptr<lc::CameraManager> manager_;
    std::shared_ptr<lc::Camera> camera_;
    bool acquired_ = false;
    bool started_ = false;
    std::unique_ptr<lc::CameraConfiguration> configuration_;
    lc::Stream* stream_ = nullptr;
    std::unique_ptr<lc::FrameBufferAllocator> allocator_;
    std::vector<std::unique_ptr<lc::Request>> requests_;
    std::vector<MappedPlane> planes_;  // by request cookie
    RawImage layout_;
    std::string id_;

    std::mutex mutex_;
    std::condition_variable completed_changed_;
    std::deque<lc::Request*> completed_;  // guarded by mutex_
    bool disconnected_ = false;           // guarded by mutex_

    NewestBufferPicker picker_;
    log::Throttle conversion_warnings_{5.0};
    cv::Mat scratch_;
};

LibcameraSession::~LibcameraSession() {
    if (started_) camera_->stop();  // returns every request; none completes after this
    if (camera_) {
        camera_->requestCompleted.disconnect(this);
        camera_->disconnected.disconnect(this);
    }
    requests_.clear();
    planes_.clear();
    if (allocator_ && stream_) allocator_->free(stream_);
    allocator_.reset();
    configuration_.reset();
    if (acquired_) camera_->release();
    camera_.reset();
    if (manager_) manager_->stop();
}

Status LibcameraSession::choose_format(lc::StreamConfiguration& stream, const CaptureConfig& config) {
    const std::vector<lc::PixelFormat> offered = stream.formats().pixelformats();
    auto is_offered = [&](const lc::PixelFormat& f) {
        return std::find(offered.begin(), offered.end(), f) != offered.end();
    };
    const GreyFriendlyFormat* chosen = nullptr;
    for (const auto& candidate : kGreyFriendlyFormats) {
        if (candidate.format == config.pixel_format && is_offered(candidate.libcamera_format)) chosen = &candidate;
    }
    for (const auto& candidate : kGreyFriendlyFormats) {
        if (!chosen && is_offered(candidate.libcamera_format)) chosen = &candidate;
    }
    if (!chosen) {
        std::string list;
        for (const auto& f : offered) list += (list.empty() ? "" : ", ") + f.toString();
        return make_error("libcamera:" + id_ + ": offers none of R8, NV12, YUV420, YUYV, UYVY (it has: " + list + ")");
    }
    if (chosen->format != config.pixel_format) {
        log::info(kLog, "libcamera:" + id_ + ": capture.pixel_format " +
                            std::string(config::name_of(config.pixel_format, kPixelFormatNames)) +
                            " is not a grey-friendly stream format here; using " + chosen->libcamera_format.toString());
    }
    stream.pixelFormat = chosen->libcamera_format;
    layout_.format = chosen->format;
    return {};
}

lc::ControlList LibcameraSession::start_controls(const CaptureConfig& config) const {
    lc::ControlList controls(camera_->controls());
    const lc::ControlInfoMap& available = camera_->controls();
    const std::string name = "libcamera:" + id_;
    if (available.count(lc::controls::FrameDurationLimits.id())) {
        const auto frame_us = static_cast<std::int64_t>(std::llround(1e6 / config.fps));
        const std::array<std::int64_t, 2> limits{frame_us, frame_us};
        controls.set(lc::controls::FrameDurationLimits, lc::Span<const std::int64_t, 2>(limits));
    } else {
        log::warn(kLog, name + ": no FrameDurationLimits control; capture.fps is left to the camera");
    }
    if (config.exposure_us > 0 || config.gain > 0) {
        if (available.count(lc::controls::AeEnable.id())) controls.set(lc::controls::AeEnable, false);
    }
    if (config.exposure_us > 0) {
        if (available.count(lc::controls::ExposureTime.id())) {
            controls.set(lc::controls::ExposureTime, static_cast<std::int32_t>(config.exposure_us));
        } else {
            log::warn(kLog, name + ": no ExposureTime control; capture.exposure_us is ignored");
        }
    }
    if (config.gain > 0) {
        if (available.count(lc::controls::AnalogueGain.id())) {
            controls.set(lc::controls::AnalogueGain, static_cast<float>(config.gain));
        } else {
            log::warn(kLog, name + ": no AnalogueGain control; capture.gain is ignored");
        }
    }
    return controls;
}

Status LibcameraSession::start(const CaptureConfig& config) {
    manager_ = std::make_unique<lc::CameraManager>();
    if (const int rc = manager_->start(); rc != 0) {
        manager_.reset();
        return make_error(std::string("libcamera: the camera manager does not start: ") + std::strerror(-rc));
    }
    const auto cameras = manager_->cameras();
    if (cameras.empty()) return make_error("libcamera: no camera found");
    if (config.device.empty() || config.device.rfind("/dev/", 0) == 0) {
        camera_ = cameras.front();
    } else {
        camera_ = manager_->get(config.device);
        if (!camera_) {
            std::string ids;
            for (const auto& camera : cameras) ids += (ids.empty() ? "" : ", ") + camera->id();
            return make_error("libcamera: no camera '" + config.device + "' (there are: " + ids + ")");
        }
    }
    id_ = camera_->id();
    const std::string name = "libcamera:" + id_;
    if (const int rc = camera_->acquire(); rc != 0) {
        return make_error(name + ": cannot acquire (in use by another process?): " + std::strerror(-rc));
    }
    acquired_ = true;

    const std::vector<lc::StreamRole> roles{lc::StreamRole::Viewfinder};
    configuration_ = camera_->generateConfiguration(roles);
    if (!configuration_ || configuration_->size() != 1) return make_error(name + ": no viewfinder configuration");
    lc::StreamConfiguration& stream_config = configuration_->at(0);
    if (auto status = choose_format(stream_config, config); !status) return status;
    stream_config.size = lc::Size(static_cast<unsigned int>(config.width), static_cast<unsigned int>(config.height));
    stream_config.bufferCount = static_cast<unsigned int>(config.buffer_count);
    if (configuration_->validate() == lc::CameraConfiguration::Invalid) {
        return make_error(name + ": the configuration " + stream_config.toString() + " is invalid");
    }
    const auto adjusted =
        std::find_if(kGreyFriendlyFormats.begin(), kGreyFriendlyFormats.end(),
                     [&](const GreyFriendlyFormat& f) { return f.libcamera_format == stream_config.pixelFormat; });
    if (adjusted == kGreyFriendlyFormats.end()) {
        return make_error(name + ": the camera adjusted the format to " + stream_config.pixelFormat.toString() +
                          ", which is not grey-friendly");
    }
    layout_.format = adjusted->format;
    if (auto size = check_delivered_size(name, config, static_cast<int>(stream_config.size.width),
                                         static_cast<int>(stream_config.size.height));
        !size) {
        return size;
    }
    if (const int rc = camera_->configure(configuration_.get()); rc != 0) {
        return make_error(name + ": configure failed: " + std::strerror(-rc));
    }
    stream_ = stream_config.stream();
    layout_.width = static_cast<int>(stream_config.size.width);
    layout_.height = static_cast<int>(stream_config.size.height);
    layout_.bytes_per_line = static_cast<int>(stream_config.stride);

    allocator_ = std::make_unique<lc::FrameBufferAllocator>(camera_);
    if (allocator_->allocate(stream_) < 0) return make_error(name + ": cannot allocate frame buffers");
    const auto& buffers = allocator_->buffers(stream_);
    for (std::size_t i = 0; i < buffers.size(); ++i) {
        const lc::FrameBuffer::Plane& plane = buffers[i]->planes().front();
        const std::size_t mapped_length = static_cast<std::size_t>(plane.offset) + plane.length;
        void* base = mmap(nullptr, mapped_length, PROT_READ, MAP_SHARED, plane.fd.get(), 0);
        if (base == MAP_FAILED) return make_error(name + ": cannot map a frame buffer: " + std::strerror(errno));
        planes_.emplace_back(base, mapped_length, plane.offset);
        std::unique_ptr<lc::Request> request = camera_->createRequest(i);
        if (!request || request->addBuffer(stream_, buffers[i].get()) != 0) {
            return make_error(name + ": cannot create a capture request");
        }
        requests_.push_back(std::move(request));
    }

    camera_->requestCompleted.connect(this, &LibcameraSession::on_request_completed);
    camera_->disconnected.connect(this, &LibcameraSession::on_disconnected);
    lc::ControlList controls = start_controls(config);
    if (const int rc = camera_->start(&controls); rc != 0) {
        return make_error(name + ": start failed: " + std::strerror(-rc));
    }
    started_ = true;
    for (auto& request : requests_) {
        if (auto status = requeue(request.get()); !status) return status;
    }
    log::info(kLog, name + ": streaming " + stream_config.toString());
    return {};
}

void LibcameraSession::on_request_completed(lc::Request* request) {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        completed_.push_back(request);
    }
    completed_changed_.notify_one();
}

void LibcameraSession::on_disconnected() {
    {
        std::lock_guard<std::mutex> lock(mutex_);
        disconnected_ = true;
    }
    completed_changed_.notify_one();
}

Status LibcameraSession::requeue(lc::Request* request) {
    request->reuse(lc::Request::ReuseBuffers);
    if (const int rc = camera_->queueRequest(request); rc != 0) {
        return make_error("libcamera:" + id_ + ": cannot queue a request: " + std::strerror(-rc));
    }
    return {};
}

Result<bool> LibcameraSession::wait_frame(int timeout_ms, Frame& frame, FrameSourceCounters& counters) {
    std::deque<lc::Request*> ready;
    {
        std::unique_lock<std::mutex> lock(mutex_);
        completed_changed_.wait_for(lock, std::chrono::milliseconds(timeout_ms),
                                    [this] { return !completed_.empty() || disconnected_; });
        if (disconnected_) return make_error("libcamera:" + id_ + ": the camera was disconnected");
        ready.swap(completed_);
    }
    // Keep the newest good request, hand the older ones straight back (a request's cookie is its index).
    for (lc::Request* request : ready) {
        lc::FrameBuffer* buffer = request->findBuffer(stream_);
        const bool good = request->status() == lc::Request::RequestComplete && buffer &&
                          buffer->metadata().status == lc::FrameMetadata::FrameSuccess;
        const std::uint32_t sequence = buffer ? buffer->metadata().sequence : 0;
        if (const auto back = picker_.offer(request->cookie(), sequence, good, counters)) {
            if (auto status = requeue(requests_[*back].get()); !status) return status.error();
        }
    }
    const auto newest_index = picker_.take_newest();
    if (!newest_index) return false;
    lc::Request* newest = requests_[*newest_index].get();

    lc::FrameBuffer* buffer = newest->findBuffer(stream_);
    RawImage raw = layout_;
    raw.bytes = planes_[newest->cookie()].bytes(buffer->metadata().planes().front().bytesused);
    const Status converted = convert_to_grey(raw, frame.image, scratch_);
    const std::int64_t sensor_time = sensor_timestamp_ns(newest->metadata());
    frame.capture_time =
        Timestamp::from_ns(sensor_time != 0 ? sensor_time : static_cast<std::int64_t>(buffer->metadata().timestamp));
    if (auto status = requeue(newest); !status) return status.error();
    if (!converted) {
        ++counters.images_skipped;
        conversion_warnings_.warn(kLog, "libcamera:" + id_ + ": " + converted.message());
        return false;
    }
    return true;
}

}  // namespace

bool libcamera_available() { return true; }

Result<std::unique_ptr<CameraSession>> open_libcamera_session(const CaptureConfig& config) {
    auto session = std::make_unique<LibcameraSession>();
    if (auto status = session->start(config); !status) return status.error();
    return std::unique_ptr<CameraSession>(std::move(session));
}

Result<std::unique_ptr<FrameSource>> make_libcamera_source(const CaptureConfig& config) {
    const std::string name = "libcamera:" + (config.device.empty() ? std::string("first") : config.device);
    return std::unique_ptr<FrameSource>(
        std::make_unique<ReconnectingSource>(name, config, [config] { return open_libcamera_session(config); }));
}

#else

namespace {
Error missing_libcamera() {
    return make_error(
        "capture.kind libcamera: this build of kuupvo lacks libcamera (pkg-config found no libcamera "
        "when it was built; install libcamera-dev and rebuild)");
}
}  // namespace

bool libcamera_available() { return false; }

Result<std::unique_ptr<CameraSession>> open_libcamera_session(const CaptureConfig&) { return missing_libcamera(); }

Result<std::unique_ptr<FrameSource>> make_libcamera_source(const CaptureConfig&) { return missing_libcamera(); }

#endif

}  // namespace kuupvo::capture
