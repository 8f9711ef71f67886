#include <doctest/doctest.h>

#include <condition_variable>
#include <mutex>

#include "daemon/annotation_worker.hpp"

using kuupvo::Timestamp;
using kuupvo::daemon::AnnotationWorker;
namespace vo = kuupvo::vo;

namespace {

/// A sink that holds each frame until the test lets it go, so that the worker stays busy as long as the test says.
struct HeldSink {
    std::mutex mutex;
    std::condition_variable changed;
    int entered = 0, released = 0;
    std::vector<std::uint64_t> sequences;
    std::vector<int> widths;

    AnnotationWorker::Sink sink() {
        return [this](const vo::Odometry& odometry, const cv::Mat& annotated) -> kuupvo::Status {
            std::unique_lock lock(mutex);
            const int mine = entered++;
            sequences.push_back(odometry.sequence);
            widths.push_back(annotated.cols);
            changed.notify_all();
            changed.wait(lock, [&] { return released > mine; });
            return {};
        };
    }
    void wait_entered(int n) {
        std::unique_lock lock(mutex);
        changed.wait(lock, [&] { return entered >= n; });
    }
    void release_one() {
        std::lock_guard lock(mutex);
        ++released;
        changed.notify_all();
    }
};

vo::Odometry frame(std::uint64_t sequence) {
    vo::Odometry odometry;
    odometry.sequence = sequence;
    odometry.view.image = cv::Mat(60, 80, CV_8UC1, cv::Scalar(static_cast<double>(sequence)));
    return odometry;
}

Timestamp at_ms(std::int64_t ms) { return Timestamp::from_ns(ms * 1'000'000); }

}  // namespace

TEST_CASE("annotation worker: a due frame is dropped while the last is in work, one not due is only skipped") {
    HeldSink held;
    {
        AnnotationWorker worker("preview", 160, 0.5, AnnotationWorker::WhenBusy::drop, held.sink());
        CHECK(worker.offer(frame(1), cv::Mat(), at_ms(0)) == AnnotationWorker::Offer::taken);
        held.wait_entered(1);
        // 0.2 s later: not due (2 Hz); 0.6 s later: due, but the first is still in the sink.
        CHECK(worker.offer(frame(2), cv::Mat(), at_ms(200)) == AnnotationWorker::Offer::not_due);
        CHECK(worker.offer(frame(3), cv::Mat(), at_ms(600)) == AnnotationWorker::Offer::dropped);
        CHECK(worker.offer(frame(4), cv::Mat(), at_ms(650)) == AnnotationWorker::Offer::dropped);
        held.release_one();
        worker.drain();
        // Idle again: the next due frame is taken, and its image is the worker's own copy.
        vo::Odometry fifth = frame(5);
        CHECK(worker.offer(fifth, cv::Mat(), at_ms(700)) == AnnotationWorker::Offer::taken);
        fifth.view.image.setTo(cv::Scalar(255));  // the pipeline overwrites its buffer with the next frame
        held.wait_entered(2);
        held.release_one();
        worker.drain();
        const AnnotationWorker::Counters counters = worker.counters();
        CHECK(counters.taken == 2);
        CHECK(counters.dropped == 2);
        CHECK(counters.written == 2);
        CHECK(counters.failed == 0);
    }
    CHECK(held.sequences == std::vector<std::uint64_t>{1, 5});
    CHECK(held.widths == std::vector<int>{160, 160});
}

TEST_CASE("annotation worker: an annotated replay waits for the worker and loses no frame") {
    std::vector<std::uint64_t> sequences;
    std::vector<int> grey;
    {
        AnnotationWorker worker("annotated replay", 80, 0.0, AnnotationWorker::WhenBusy::wait,
                                [&](const vo::Odometry& odometry, const cv::Mat& annotated) -> kuupvo::Status {
                                    sequences.push_back(odometry.sequence);
                                    grey.push_back(annotated.at<cv::Vec3b>(10, 10)[0]);
                                    return {};
                                });
        for (std::uint64_t s = 0; s < 20; ++s) {
            vo::Odometry odometry = frame(s);
            CHECK(worker.offer(odometry, cv::Mat(), at_ms(0)) == AnnotationWorker::Offer::taken);
            odometry.view.image.setTo(cv::Scalar(255));
        }
        worker.drain();
        CHECK(worker.counters().dropped == 0);
        CHECK(worker.counters().written == 20);
    }
    REQUIRE(sequences.size() == 20);
    for (std::size_t s = 0; s < 20; ++s) {
        CHECK(sequences[s] == s);
        CHECK(grey[s] == static_cast<int>(s));  // each frame's own pixels, not the buffer's later contents
    }
}

TEST_CASE("annotation worker: a frame that cannot be drawn, or that the sink refuses, is counted as failed") {
    int calls = 0;
    AnnotationWorker worker("preview", 160, 0.0, AnnotationWorker::WhenBusy::wait,
                            [&](const vo::Odometry&, const cv::Mat&) -> kuupvo::Status {
                                ++calls;
                                return kuupvo::make_error("LCM: publishing failed");
                            });
    vo::Odometry no_image;  // an error exit before preprocessing, and no camera frame either
    worker.offer(no_image, cv::Mat(), at_ms(0));
    worker.offer(frame(1), cv::Mat(), at_ms(0));
    // The camera frame stands in for an empty view.
    worker.offer(no_image, cv::Mat(40, 40, CV_8UC3, cv::Scalar(1, 2, 3)), at_ms(0));
    worker.drain();
    CHECK(worker.counters().failed == 3);
    CHECK(worker.counters().written == 0);
    CHECK(calls == 2);
}
