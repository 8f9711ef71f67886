#include "vo/features/exact_linear_resize.hpp"

#include <cstring>

#include <opencv2/core/hal/intrin.hpp>
#include <opencv2/core/softfloat.hpp>
#include <opencv2/imgproc.hpp>

#include "common/log.hpp"

namespace kuupvo::vo {

namespace {
constexpr int kOne = 256;  // the weights' 8 fractional bits
}  // namespace

ExactLinearResize::Axis ExactLinearResize::axis(int from, int to) {
    Axis a;
    a.first.resize(static_cast<std::size_t>(to));
    a.weight_pairs.reserve(2 * static_cast<std::size_t>(to));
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
        a.first[static_cast<std::size_t>(i)] = first;
        a.weight_pairs.push_back(static_cast<std::int16_t>(kOne - second_weight));
        a.weight_pairs.push_back(static_cast<std::int16_t>(second_weight));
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
    if (!p.same_as_opencv)
        log::warn("resize", log::str("the exact resize from ", from.width, "x", from.height, " to ", to.width, "x",
                                     to.height, " differs from cv::resize in this OpenCV; it falls back to OpenCV"));
    plans_.push_back(std::move(p));
    return plans_.back();
}

bool ExactLinearResize::runs_here(cv::Size from, cv::Size to) {
    return sizes_supported(from, to) && plan(from, to).same_as_opencv;
}

void ExactLinearResize::resize(const cv::Mat& src, cv::Mat& dst, cv::Size size) {
    if (src.type() == CV_8UC1 && sizes_supported(src.size(), size)) {
        const Plan& p = plan(src.size(), size);
        if (p.same_as_opencv) {
            run(p, src, dst);
            return;
        }
    }
    cv::resize(src, dst, size, 0, 0, cv::INTER_LINEAR_EXACT);
}

void ExactLinearResize::run(const Plan& plan, const cv::Mat& src, cv::Mat& dst) {
    dst.create(plan.to, CV_8UC1);
    const int width = plan.from.width;
    blended_row_.resize(static_cast<std::size_t>(width));
    std::int16_t* blended = blended_row_.data();
    // The blends are 255 x 256 at most; less 2^15 they fit signed lanes, and a dot product of such a pair with
    // weights that sum to 2^8 comes out 2^23 low.
    constexpr std::uint16_t kHalf16 = 1u << 15;
    constexpr std::int32_t kBias = (1 << 23) + (1 << 15);  // the 2^23 back, and half of the final 2^16 to round
    const cv::v_uint16x8 half16 = cv::v_setall_u16(kHalf16);
    const cv::v_int32x4 bias = cv::v_setall_s32(kBias);
    for (int y = 0; y < plan.to.height; ++y) {
        const auto k = static_cast<std::size_t>(y);
        const std::uint8_t* upper = src.ptr<std::uint8_t>(plan.y.first[k]);
        const std::uint8_t* lower = src.ptr<std::uint8_t>(plan.y.first[k] + 1);
        const auto a = static_cast<std::uint16_t>(plan.y.weight_pairs[2 * k]);
        const auto b = static_cast<std::uint16_t>(plan.y.weight_pairs[2 * k + 1]);
        const cv::v_uint16x8 va = cv::v_setall_u16(a), vb = cv::v_setall_u16(b);
        int x = 0;
        for (; x + 8 <= width; x += 8) {
            const cv::v_uint16x8 sum = cv::v_add_wrap(cv::v_mul_wrap(cv::v_load_expand(upper + x), va),
                                                      cv::v_mul_wrap(cv::v_load_expand(lower + x), vb));
            cv::v_store(blended + x, cv::v_reinterpret_as_s16(cv::v_sub_wrap(sum, half16)));
        }
        for (; x < width; ++x)
            blended[x] = static_cast<std::int16_t>(static_cast<int>(upper[x] * a + lower[x] * b) - kHalf16);
        std::uint8_t* out = dst.ptr<std::uint8_t>(y);
        const int* first = plan.x.first.data();
        const std::int16_t* weights = plan.x.weight_pairs.data();
        // Four outputs' source pairs in one vector, a pair to a 32-bit lane. (OpenCV's v_lut_pairs does this with a
        // misaligned int load, which UBSan stops.)
        const auto pairs = [blended, first](int u) {
            std::int32_t lanes[4];
            for (int k = 0; k < 4; ++k) std::memcpy(&lanes[k], blended + first[u + k], sizeof(lanes[k]));
            return cv::v_reinterpret_as_s16(cv::v_int32x4(lanes[0], lanes[1], lanes[2], lanes[3]));
        };
        int u = 0;
        for (; u + 8 <= plan.to.width; u += 8) {
            const cv::v_int32x4 low = cv::v_dotprod(pairs(u), cv::v_load(weights + 2 * u)) + bias;
            const cv::v_int32x4 high = cv::v_dotprod(pairs(u + 4), cv::v_load(weights + 2 * u + 8)) + bias;
            cv::v_pack_u_store(out + u, cv::v_pack(low >> 16, high >> 16));
        }
        for (; u < plan.to.width; ++u) {
            const int i = first[u];
            const std::int32_t dot = blended[i] * weights[2 * u] + blended[i + 1] * weights[2 * u + 1];
            out[u] = static_cast<std::uint8_t>((dot + kBias) >> 16);
        }
    }
}

}  // namespace kuupvo::vo
