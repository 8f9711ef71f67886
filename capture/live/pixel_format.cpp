#include "capture/live/pixel_format.hpp"

#include <bit>
#include <cstring>

#include <linux/videodev2.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "common/log.hpp"

namespace kuupvo::capture {
namespace {

static_assert(std::endian::native == std::endian::little,
              "the 16-bit V4L2 formats are little-endian and read here as native words");

struct FormatInfo {
    PixelFormat format;
    std::uint32_t fourcc;
    int bits_per_sample;   ///< significant bits of one sample
    int min_bytes_per_px;  ///< of the first plane: the least stride is width times this
};

constexpr std::array<FormatInfo, 11> kFormats{{
    {PixelFormat::grey, V4L2_PIX_FMT_GREY, 8, 1},
    {PixelFormat::y10, V4L2_PIX_FMT_Y10, 10, 2},
    {PixelFormat::y12, V4L2_PIX_FMT_Y12, 12, 2},
    {PixelFormat::y16, V4L2_PIX_FMT_Y16, 16, 2},
    {PixelFormat::yuyv, V4L2_PIX_FMT_YUYV, 8, 2},
    {PixelFormat::uyvy, V4L2_PIX_FMT_UYVY, 8, 2},
    {PixelFormat::nv12, V4L2_PIX_FMT_NV12, 8, 1},
    {PixelFormat::yuv420, V4L2_PIX_FMT_YUV420, 8, 1},
    {PixelFormat::mjpeg, V4L2_PIX_FMT_MJPEG, 8, 0},
    {PixelFormat::rggb8, V4L2_PIX_FMT_SRGGB8, 8, 1},
    {PixelFormat::rg10, V4L2_PIX_FMT_SRGGB10, 10, 2},
}};

const FormatInfo& info_of(PixelFormat format) {
    for (const auto& info : kFormats) {
        if (info.format == format) return info;
    }
    return kFormats[0];  // unreachable: the table lists every enumerator
}

std::string describe_image(const RawImage& raw) {
    return log::str(config::name_of(raw.format, kPixelFormatNames), " ", raw.width, "x", raw.height);
}

/// Wraps the first plane as a Mat of `type` (no copy); the caller checked the size.
cv::Mat plane_view(const RawImage& raw, int type, int stride) {
    return cv::Mat(raw.height, raw.width, type, const_cast<std::uint8_t*>(raw.bytes.data()),
                   static_cast<std::size_t>(stride));
}

/// Every second byte of each row, starting at `offset`: the Y samples of packed 4:2:2.
void take_packed_luma(const RawImage& raw, int stride, int offset, cv::Mat& grey) {
    for (int y = 0; y < raw.height; ++y) {
        const std::uint8_t* in = raw.bytes.data() + static_cast<std::size_t>(y) * stride + offset;
        std::uint8_t* out = grey.ptr<std::uint8_t>(y);
        for (int x = 0; x < raw.width; ++x) out[x] = in[2 * x];
    }
}

/// The shift that moves a sample's top 8 bits into the low byte of its 16-bit word.
int shift_to_8_bits(const RawImage& raw, int bits) {
    return raw.alignment == SampleAlignment::high_bits ? 8 : bits - 8;
}

}  // namespace

std::uint32_t v4l2_fourcc_of(PixelFormat format) { return info_of(format).fourcc; }

std::optional<PixelFormat> pixel_format_of_v4l2_fourcc(std::uint32_t fourcc) {
    for (const auto& info : kFormats) {
        if (info.fourcc == fourcc) return info.format;
    }
    return std::nullopt;
}

std::string fourcc_text(std::uint32_t fourcc) {
    std::string text;
    for (int i = 0; i < 4; ++i) {
        const char c = static_cast<char>((fourcc >> (8 * i)) & 0xff);
        if (c != ' ') text += (c >= 32 && c < 127) ? c : '?';
    }
    return text;
}

Status convert_to_grey(const RawImage& raw, cv::Mat& grey, cv::Mat& scratch) {
    if (raw.width <= 0 || raw.height <= 0) {
        return make_error(log::str(describe_image(raw), ": image size must be positive"));
    }
    // Writing into an image someone else still holds (the previous frame, kept by a consumer) would change it
    // under them: reuse the buffer only when this is its sole owner.
    if (grey.u != nullptr && grey.u->refcount > 1) grey = cv::Mat();
    const FormatInfo& info = info_of(raw.format);
    if (raw.format == PixelFormat::mjpeg) {
        if (raw.bytes.empty()) return make_error(describe_image(raw) + ": empty JPEG buffer");
        const cv::Mat encoded(1, static_cast<int>(raw.bytes.size()), CV_8UC1,
                              const_cast<std::uint8_t*>(raw.bytes.data()));
        // Decoded into a fresh image: imdecode into `grey` would leave the previous frame there on failure.
        cv::Mat decoded = cv::imdecode(encoded, cv::IMREAD_GRAYSCALE);
        if (decoded.empty()) return make_error(describe_image(raw) + ": the JPEG does not decode");
        if (decoded.cols != raw.width || decoded.rows != raw.height) {
            return make_error(log::str(describe_image(raw), ": the JPEG decodes to ", decoded.cols, "x", decoded.rows));
        }
        grey = std::move(decoded);
        return {};
    }

    const int min_stride = raw.width * info.min_bytes_per_px;
    const int stride = raw.bytes_per_line == 0 ? min_stride : raw.bytes_per_line;
    if (stride < min_stride) {
        return make_error(
            log::str(describe_image(raw), ": ", stride, " bytes per line, at least ", min_stride, " needed"));
    }
    if (info.min_bytes_per_px == 2 && stride % 2 != 0) {
        return make_error(log::str(describe_image(raw), ": ", stride, " bytes per line is odd for 16-bit samples"));
    }
    // The last row needs only its pixels, not its padding; the chroma planes of NV12/YU12 are not read.
    const std::size_t needed = static_cast<std::size_t>(stride) * static_cast<std::size_t>(raw.height - 1) +
                               static_cast<std::size_t>(min_stride);
    if (raw.bytes.size() < needed) {
        return make_error(
            log::str(describe_image(raw), ": buffer of ", raw.bytes.size(), " bytes, ", needed, " needed"));
    }

    grey.create(raw.height, raw.width, CV_8UC1);
    switch (raw.format) {
        case PixelFormat::grey:
        case PixelFormat::nv12:
        case PixelFormat::yuv420: plane_view(raw, CV_8UC1, stride).copyTo(grey); break;
        case PixelFormat::y10:
        case PixelFormat::y12:
        case PixelFormat::y16: {
            const int shift = raw.format == PixelFormat::y16 ? 8 : shift_to_8_bits(raw, info.bits_per_sample);
            plane_view(raw, CV_16UC1, stride).convertTo(grey, CV_8U, 1.0 / static_cast<double>(1 << shift));
            break;
        }
        case PixelFormat::yuyv: take_packed_luma(raw, stride, 0, grey); break;
        case PixelFormat::uyvy: take_packed_luma(raw, stride, 1, grey); break;
        case PixelFormat::rggb8:
            // OpenCV names a Bayer pattern by its second row's second and third pixels: RGGB is its "BG".
            cv::cvtColor(plane_view(raw, CV_8UC1, stride), grey, cv::COLOR_BayerBG2GRAY);
            break;
        case PixelFormat::rg10: {
            cv::cvtColor(plane_view(raw, CV_16UC1, stride), scratch, cv::COLOR_BayerBG2GRAY);
            const int shift = shift_to_8_bits(raw, info.bits_per_sample);
            scratch.convertTo(grey, CV_8U, 1.0 / static_cast<double>(1 << shift));
            break;
        }
        case PixelFormat::mjpeg: break;  // decoded above
    }
    return {};
}

}  // namespace kuupvo::capture
