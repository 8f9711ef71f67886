#pragma once
// The pixel formats a live camera may deliver and their conversion to the 8-bit grey image the pipeline works on.
// Pure functions over a buffer: the V4L2 and libcamera sources call them, the tests feed them hand-made buffers.
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include <opencv2/core/mat.hpp>

#include "common/config/schema.hpp"
#include "common/result.hpp"

namespace kuupvo::capture {

enum class PixelFormat {
    grey,    ///< 8-bit luma
    y10,     ///< 10-bit luma in 16-bit little-endian words
    y12,     ///< 12-bit luma in 16-bit little-endian words
    y16,     ///< 16-bit luma, little-endian
    yuyv,    ///< packed 4:2:2, Y0 U Y1 V
    uyvy,    ///< packed 4:2:2, U Y0 V Y1
    nv12,    ///< Y plane, then interleaved UV at half resolution
    yuv420,  ///< planar Y, U, V (I420 / YU12)
    mjpeg,   ///< motion JPEG, one JPEG per buffer
    rggb8,   ///< Bayer RGGB, 8 bit
    rg10,    ///< Bayer RGGB, 10 bit in 16-bit little-endian words (the IMX219 through a Jetson's VI)
};

/// Config names are the V4L2 fourcc codes (as `v4l2-ctl --list-formats` prints them).
inline constexpr std::array<config::Name<PixelFormat>, 11> kPixelFormatNames{{
    {"GREY", PixelFormat::grey},
    {"Y10", PixelFormat::y10},
    {"Y12", PixelFormat::y12},
    {"Y16", PixelFormat::y16},
    {"YUYV", PixelFormat::yuyv},
    {"UYVY", PixelFormat::uyvy},
    {"NV12", PixelFormat::nv12},
    {"YU12", PixelFormat::yuv420},
    {"MJPG", PixelFormat::mjpeg},
    {"RGGB", PixelFormat::rggb8},
    {"RG10", PixelFormat::rg10},
}};

/// The V4L2 fourcc of a format (V4L2_PIX_FMT_*), and back; nullopt for a fourcc kuupvo cannot convert.
std::uint32_t v4l2_fourcc_of(PixelFormat format);
std::optional<PixelFormat> pixel_format_of_v4l2_fourcc(std::uint32_t fourcc);
/// "RG10" for 0x30314752: the four characters of a fourcc, for messages.
std::string fourcc_text(std::uint32_t fourcc);

/// Where the significant bits of a sample stored in a 16-bit word lie. V4L2 defines them right-justified (low bits);
/// the VI of a Jetson Xavier or Orin writes RAW10 left-justified into bits 15..6 instead.
enum class SampleAlignment { low_bits, high_bits };

/// One image as the device delivered it.
struct RawImage {
    std::span<const std::uint8_t> bytes;  ///< the bytes the device filled (V4L2 bytesused)
    int width = 0;                        ///< [px]
    int height = 0;                       ///< [px]
    int bytes_per_line = 0;               ///< stride of the first plane [bytes]; 0 means tightly packed
    PixelFormat format = PixelFormat::grey;
    SampleAlignment alignment = SampleAlignment::low_bits;  ///< for the formats of more than 8 bits per sample
};

/// Converts to 8-bit grey (CV_8UC1, width x height): samples of more than 8 bits are scaled to 8 bits (rounded),
/// Bayer mosaics are demosaiced and turned into luma, a YUV image gives its Y plane. `grey` is reused when it has
/// the right size and no other Mat shares it, as is `scratch` for 16-bit intermediates (no allocation per frame).
/// A buffer too small for its size and stride, or a JPEG that does not decode to the stated size, is an error
/// saying so.
Status convert_to_grey(const RawImage& raw, cv::Mat& grey, cv::Mat& scratch);

}  // namespace kuupvo::capture
