#include "daemon/annotation_worker.hpp"

#include <sys/resource.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "vo/annotation/annotated_frame.hpp"

namespace kuupvo::daemon {

namespace {
constexpr const char* kLog = "annotation";
/// The nice value of the worker's thread: the scheduler gives it what the VO and capture threads leave over.
constexpr int kWorkerNice = 19;
}  // namespace

AnnotationWorker::AnnotationWorker(std::string name, int width, double min_interval_s, WhenBusy when_busy, Sink sink)
    : name_(std::move(name)),
      width_(width),
      min_interval_ns_(static_cast<std::int64_t>(min_interval_s * 1e9)),
      when_busy_(when_busy),
      sink_(std::move(sink)),
      thread_([this] { run(); }) {}

AnnotationWorker::~AnnotationWorker() {
    {
        std::lock_guard lock(mutex_);
        stop_ = true;
    }
    changed_.notify_all();
    thread_.join();
}

AnnotationWorker::Offer AnnotationWorker::offer(const vo::Odometry& odometry, const cv::Mat& camera_image,
                                                Timestamp now) {
    if (last_taken_ && now.ns - last_taken_->ns < min_interval_ns_) return Offer::not_due;
    std::unique_lock lock(mutex_);
    if (busy_) {
        if (when_busy_ == WhenBusy::drop) {
            ++counters_.dropped;
            return Offer::dropped;
        }
        changed_.wait(lock, [this] { return !busy_; });
    }
    // The copies are the VO thread's whole share of the work: the view's image is the pipeline's buffer, which the
    // next frame overwrites.
    pending_ = odometry;
    if (odometry.view.image.empty()) {
        camera_image.copyTo(pending_image_);
    } else {
        odometry.view.image.copyTo(pending_image_);
        pending_.view.image = pending_image_;
    }
    busy_ = true;
    ++counters_.taken;
    last_taken_ = now;
    lock.unlock();
    changed_.notify_all();
    return Offer::taken;
}

void AnnotationWorker::drain() {
    std::unique_lock lock(mutex_);
    changed_.wait(lock, [this] { return !busy_; });
}

AnnotationWorker::Counters AnnotationWorker::counters() const {
    std::lock_guard lock(mutex_);
    return counters_;
}

void AnnotationWorker::run() {
    if (when_busy_ == WhenBusy::drop && setpriority(PRIO_PROCESS, static_cast<id_t>(gettid()), kWorkerNice) != 0)
        log::warn(kLog, name_ + ": cannot lower the worker's priority: " + std::strerror(errno));
    vo::Odometry odometry;
    cv::Mat image;
    while (true) {
        {
            std::unique_lock lock(mutex_);
            changed_.wait(lock, [this] { return busy_ || stop_; });
            if (!busy_) return;
            std::swap(odometry, pending_);
            std::swap(image, pending_image_);
        }
        Result<cv::Mat> annotated = vo::annotate_frame(odometry, width_, image);
        const Status written = annotated ? sink_(odometry, *annotated) : Status(annotated.error());
        {
            std::lock_guard lock(mutex_);
            if (written) {
                ++counters_.written;
            } else {
                ++counters_.failed;
                failures_.warn(kLog, name_ + ": frame " + std::to_string(odometry.sequence) + ": " + written.message());
            }
            busy_ = false;
        }
        changed_.notify_all();
    }
}

}  // namespace kuupvo::daemon
