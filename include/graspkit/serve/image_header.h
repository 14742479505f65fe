#pragma once
/// @file
/// What a PNG or JPEG says about itself, read from its first bytes without decoding a pixel: the
/// service refuses a request on these (a decompression bomb's 100000 x 100000 header, a colour
/// PNG sent as depth) before it allocates anything for the pixels. Eigen- and OpenCV-free.

#include <cstdint>
#include <string>
#include <string_view>

namespace graspkit::serve {

/// An encoded image's header.
struct ImageHeader {
  enum class Format { kPng, kJpeg };
  Format format = Format::kPng;
  std::uint32_t width = 0;   ///< Pixels.
  std::uint32_t height = 0;  ///< Pixels.
  int bit_depth = 0;         ///< Bits per sample: PNG 1, 2, 4, 8 or 16; JPEG 8 or 12.
  int channels = 0;          ///< Samples per pixel before any palette expansion (PNG palette: 1).
  /// PNG colour type (0 grey, 2 RGB, 3 palette, 4 grey + alpha, 6 RGBA); JPEG: -1.
  int png_colour_type = -1;
};

/// "PNG" or "JPEG".
const char* ToString(ImageHeader::Format format);

/// Reads the header of a PNG (signature, then IHDR: its length, type, CRC and fields) or a JPEG
/// (SOI, then the markers up to the first start-of-frame). A PNG's remaining chunks are walked
/// too (every chunk inside the bytes, with a matching CRC, an IDAT, an IEND), so that the decoder
/// never meets a broken file. `field` names the bytes in messages ("rgb.encoded").
/// @throws std::invalid_argument "<field>: ..." for bytes that are neither, a truncated or
///   corrupt header, a zero size or an invalid bit depth / colour type.
ImageHeader ReadImageHeader(std::string_view bytes, const std::string& field);

}  // namespace graspkit::serve
