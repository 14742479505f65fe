#include "graspkit/serve/image_header.h"

#include <stdexcept>

#include "graspkit/core/checksum.h"
#include "graspkit/core/text.h"

namespace graspkit::serve {
namespace {

constexpr std::string_view kPngSignature("\x89PNG\r\n\x1a\n", 8);

std::uint32_t Be32(const unsigned char* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) | p[3];
}
std::uint32_t Be16(const unsigned char* p) { return (std::uint32_t{p[0]} << 8) | p[1]; }

[[noreturn]] void Fail(const std::string& field, const std::string& why) {
  throw std::invalid_argument(field + ": " + why);
}

ImageHeader ReadPng(std::string_view bytes, const std::string& field) {
  const auto* b = reinterpret_cast<const unsigned char*>(bytes.data());
  const std::size_t size = bytes.size();
  if (size < 8 + 8 + 13 + 4) Fail(field, "PNG truncated in its header (" + std::to_string(size) + " bytes)");
  if (Be32(b + 8) != 13 || bytes.substr(12, 4) != "IHDR") Fail(field, "corrupt PNG (the first chunk is not a 13-byte IHDR)");
  if (Crc32(b + 12, 17) != Be32(b + 29)) Fail(field, "corrupt PNG (IHDR has a bad CRC)");
  ImageHeader h;
  h.format = ImageHeader::Format::kPng;
  h.width = Be32(b + 16);
  h.height = Be32(b + 20);
  h.bit_depth = b[24];
  h.png_colour_type = b[25];
  if (h.width == 0 || h.height == 0 || h.width > 0x7FFFFFFFu || h.height > 0x7FFFFFFFu) {
    Fail(field, "PNG header claims " + std::to_string(h.width) + "x" + std::to_string(h.height) + " pixels");
  }
  const int d = h.bit_depth;
  switch (h.png_colour_type) {  // the PNG specification's table of allowed bit depths
    case 0: h.channels = 1; if (d != 1 && d != 2 && d != 4 && d != 8 && d != 16) h.channels = 0; break;
    case 2: h.channels = 3; if (d != 8 && d != 16) h.channels = 0; break;
    case 3: h.channels = 1; if (d != 1 && d != 2 && d != 4 && d != 8) h.channels = 0; break;
    case 4: h.channels = 2; if (d != 8 && d != 16) h.channels = 0; break;
    case 6: h.channels = 4; if (d != 8 && d != 16) h.channels = 0; break;
    default: Fail(field, "corrupt PNG (colour type " + std::to_string(h.png_colour_type) + ")");
  }
  if (h.channels == 0) {
    Fail(field, "corrupt PNG (bit depth " + std::to_string(d) + " with colour type " +
                    std::to_string(h.png_colour_type) + ")");
  }
  // The other chunks: each inside the bytes with its CRC, an IDAT, an IEND.
  std::size_t at = 8 + 25;
  bool idat = false;
  for (;;) {
    if (size - at < 12) Fail(field, at == size ? "corrupt PNG (no IEND chunk)" : "corrupt PNG (chunk header truncated)");
    const std::uint32_t length = Be32(b + at);
    const std::string type = EscapeForMessage(bytes.substr(at + 4, 4));
    if (length > 0x7FFFFFFFu || length > size - at - 12) Fail(field, "corrupt PNG (chunk " + type + " truncated)");
    if (Crc32(b + at + 4, 4 + std::size_t{length}) != Be32(b + at + 8 + length)) {
      Fail(field, "corrupt PNG (chunk " + type + " has a bad CRC)");
    }
    at += 12 + std::size_t{length};
    idat = idat || type == "IDAT";
    if (type == "IEND") break;
  }
  if (!idat) Fail(field, "corrupt PNG (no IDAT chunk)");
  return h;
}

ImageHeader ReadJpeg(std::string_view bytes, const std::string& field) {
  const auto* b = reinterpret_cast<const unsigned char*>(bytes.data());
  const std::size_t size = bytes.size();
  std::size_t at = 2;
  for (;;) {
    // Fill bytes (0xFF repeated) may precede a marker.
    while (at < size && b[at] == 0xFF && at + 1 < size && b[at + 1] == 0xFF) ++at;
    if (size - at < 4 || b[at] != 0xFF) Fail(field, "corrupt JPEG (no start-of-frame marker before byte " + std::to_string(at) + ")");
    const unsigned marker = b[at + 1];
    if (marker == 0xD8 || marker == 0x01 || (marker >= 0xD0 && marker <= 0xD7)) {  // no length
      at += 2;
      continue;
    }
    if (marker == 0xD9 || marker == 0xDA) Fail(field, "corrupt JPEG (no start-of-frame marker before the scan)");
    const std::uint32_t length = Be16(b + at + 2);
    if (length < 2 || length > size - at - 2) Fail(field, "corrupt JPEG (segment truncated)");
    const bool sof = marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
    if (sof) {
      if (length < 8) Fail(field, "corrupt JPEG (start-of-frame segment too short)");
      ImageHeader h;
      h.format = ImageHeader::Format::kJpeg;
      h.bit_depth = b[at + 4];
      h.height = Be16(b + at + 5);
      h.width = Be16(b + at + 7);
      h.channels = b[at + 9];
      if (h.width == 0 || h.height == 0) {
        Fail(field, "JPEG header claims " + std::to_string(h.width) + "x" + std::to_string(h.height) + " pixels");
      }
      if (h.bit_depth != 8 && h.bit_depth != 12) Fail(field, "JPEG with " + std::to_string(h.bit_depth) + "-bit samples");
      if (h.channels != 1 && h.channels != 3 && h.channels != 4) {
        Fail(field, "JPEG with " + std::to_string(h.channels) + " components");
      }
      return h;
    }
    at += 2 + length;
  }
}

}  // namespace

const char* ToString(ImageHeader::Format format) { return format == ImageHeader::Format::kPng ? "PNG" : "JPEG"; }

ImageHeader ReadImageHeader(std::string_view bytes, const std::string& field) {
  if (bytes.empty()) Fail(field, "no image bytes");
  if (bytes.size() >= 8 && bytes.substr(0, 8) == kPngSignature) return ReadPng(bytes, field);
  if (bytes.size() >= 3 && static_cast<unsigned char>(bytes[0]) == 0xFF && static_cast<unsigned char>(bytes[1]) == 0xD8 &&
      static_cast<unsigned char>(bytes[2]) == 0xFF) {
    return ReadJpeg(bytes, field);
  }
  Fail(field, "neither PNG nor JPEG (first bytes " + QuoteForMessage(bytes.substr(0, 8)) + ")");
}

}  // namespace graspkit::serve
