#include "vo/features/exact_linear_resize.hpp"

#include <opencv2/core/hal/intrin.hpp>
#include <opencv2/core/softfloat.hpp>
#include <opencv2/imgproc.hpp>

namespace kuupvo::vo {

namespace {
constexpr int kOne = 256;  // the weights' 8 fractional bits
}  // namespace

ExactLinearResize::Axis ExactLinearResize::axis(int from, int to) {
    Axis a;
    a.first.resize(static_cast<std::size_t>(to));
    a.weight_first.resize(static_cast<std::size_t>(to));
    a.weight_second.resize(static_cast<std::size_t>(to));
    // OpenCV's: the source position of output index i is (i + 0.5) / (to / from) - 0.5; before the first pixel
    // the first is taken alone, past the last the last.
    const cv::softdouble scale = cv::softdouble::one() / cv::softdouble(static_cast<double>(to) / from);
    for (int i = 0; i < to; ++i) {
        const cv::softdouble position = scale * (cv::softdouble(i) + cv::softdouble(0.5)) - cv::softdouble(0.5);
        const int whole = cvFloor(position);
        int first = 0, second_weight = 0;
        if (whole >= from - 1) {
            first = from - 2;
            second_weight = kOne;
        } else if (whole >= 0) {
            first = whole;
            second_weight = cvRound((position - cv::softdouble(whole)) * cv::softdouble(kOne));
        }
        const auto k = static_cast<std::size_t>(i);
        a.first[k] = first;
        a.weight_first[k] = static_cast<std::uint16_t>(kOne - second_weight);
        a.weight_second[k] = static_cast<std::uint16_t>(second_weight);
    }
    return a;
}

const ExactLinearResize::Plan& ExactLinearResize::plan(cv::Size from, cv::Size to) {
    for (const Plan& p : plans_)
        if (p.from == from && p.to == to) return p;
    Plan p;
    p.from = from;
    p.to = to;
    p.x = axis(from.width, to.width);
    p.y = axis(from.height, to.height);
    cv::Mat probe(from, CV_8UC1), by_opencv, here;
    cv::RNG(from.area() + to.area()).fill(probe, cv::RNG::UNIFORM, 0, 256);
    cv::resize(probe, by_opencv, to, 0, 0, cv::INTER_LINEAR_EXACT);
    run(p, probe, here);
    p.same_as_opencv = cv::norm(by_opencv, here, cv::NORM_INF) == 0;
    plans_.push_back(std::move(p));
    return plans_.back();
}

bool ExactLinearResize::runs_here(cv::Size from, cv::Size to) {
    return from.width >= 2 && from.height >= 2 && to.width >= 1 && to.height >= 1 && plan(from, to).same_as_opencv;
}

void ExactLinearResize::resize(const cv::Mat& src, cv::Mat& dst, cv::Size size) {
    if (src.type() != CV_8UC1 || !runs_here(src.size(), size)) {
        cv::resize(src, dst, size, 0, 0, cv::INTER_LINEAR_EXACT);
        return;
    }
    run(plan(src.size(), size), src, dst);
}

void ExactLinearResize::run(const Plan& plan, const cv::Mat& src, cv::Mat& dst) {
    dst.create(plan.to, CV_8UC1);
    const int width = plan.from.width;
    blended_row_.resize(static_cast<std::size_t>(width));
    std::uint16_t* blended = blended_row_.data();
    for (int y = 0; y < plan.to.height; ++y) {
        const auto k = static_cast<std::size_t>(y);
        const std::uint8_t* upper = src.ptr<std::uint8_t>(plan.y.first[k]);
        const std::uint8_t* lower = src.ptr<std::uint8_t>(plan.y.first[k] + 1);
        const std::uint16_t a = plan.y.weight_first[k], b = plan.y.weight_second[k];
        // 255 x 256 at most: the blend fits 16 bits.
        const cv::v_uint16x8 va = cv::v_setall_u16(a), vb = cv::v_setall_u16(b);
        int x = 0;
        for (; x + 8 <= width; x += 8)
            cv::v_store(blended + x, cv::v_add_wrap(cv::v_mul_wrap(cv::v_load_expand(upper + x), va),
                                                    cv::v_mul_wrap(cv::v_load_expand(lower + x), vb)));
        for (; x < width; ++x) blended[x] = static_cast<std::uint16_t>(upper[x] * a + lower[x] * b);
        std::uint8_t* out = dst.ptr<std::uint8_t>(y);
        for (int u = 0; u < plan.to.width; ++u) {
            const auto i = static_cast<std::size_t>(u);
            const int first = plan.x.first[i];
            const std::uint32_t sum = static_cast<std::uint32_t>(blended[first]) * plan.x.weight_first[i] +
                                      static_cast<std::uint32_t>(blended[first + 1]) * plan.x.weight_second[i];
            out[u] = static_cast<std::uint8_t>((sum + (1u << 15)) >> 16);
        }
    }
}

}  // namespace kuupvo::vo
