#include "graspkit/data/cornell.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <string_view>
#include <utility>

#include <opencv2/imgcodecs.hpp>

#include "graspkit/core/checksum.h"
#include "graspkit/core/error.h"
#include "graspkit/core/file_io.h"
#include "graspkit/core/stats.h"
#include "graspkit/core/text.h"

namespace graspkit {
namespace fs = std::filesystem;
namespace {

std::string Trim(const std::string& s) {
  size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return s.substr(b, e - b);
}

// Corners farther than this from the image origin are not pixels of any camera; the bound also
// keeps the derived w and h finite.
constexpr double kMaxCoordinatePx = 1e6;

// The literal the Cornell files use for an unlabelled corner; such rectangles are skipped.
constexpr std::string_view kCornellNaN = "NaN";

bool ParseNumber(std::string_view token, double* v) {
  if (token == kCornellNaN) {
    *v = std::numeric_limits<double>::quiet_NaN();
    return true;
  }
  if (!IsPlainDecimal(token)) return false;  // strtod alone takes "0x1A", "inf", "nan(...)"
  *v = std::strtod(std::string(token).c_str(), nullptr);
  return true;
}

bool IsBlank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

// Parses exactly two numbers (plain decimals or the literal NaN) separated by blanks. Works on
// the whole string, so a NUL byte is an error rather than an end.
bool ParseTwoNumbers(const std::string& line, double* x, double* y) {
  std::vector<std::string_view> tokens;
  const std::string_view s(line);
  std::size_t i = 0;
  while (i < s.size() && tokens.size() <= 2) {
    while (i < s.size() && IsBlank(s[i])) ++i;
    const std::size_t from = i;
    while (i < s.size() && !IsBlank(s[i])) ++i;
    if (i > from) tokens.push_back(s.substr(from, i - from));
  }
  return tokens.size() == 2 && ParseNumber(tokens[0], x) && ParseNumber(tokens[1], y);
}

// A coordinate that is NaN (a skipped corner) or a finite number of pixels within range.
bool InRange(double v) { return std::isnan(v) || std::abs(v) <= kMaxCoordinatePx; }

std::uint32_t BigEndian32(const unsigned char* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) | p[3];
}

constexpr std::string_view kPngSignature("\x89PNG\r\n\x1a\n", 8);

bool HasPngSignature(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  char head[8] = {};
  in.read(head, sizeof head);
  return in.gcount() == 8 && std::string_view(head, 8) == kPngSignature;
}

// Checks a PNG's chunk structure (signature, IHDR first, every chunk inside the file with a
// matching CRC-32, an IDAT, IEND) so that libpng, which prints its own line to stderr before
// OpenCV reports a failure, never sees a broken file.
// @throws DataError "<path>: corrupt PNG (chunk IDAT truncated)" and the like.
void CheckPngChunks(const std::string& bytes, const fs::path& path) {
  const auto* b = reinterpret_cast<const unsigned char*>(bytes.data());
  const std::size_t size = bytes.size();
  const auto fail = [&](const std::string& why) {
    throw DataError(path.string() + ": corrupt PNG (" + why + ")");
  };
  if (size < 8 || std::string_view(bytes).substr(0, 8) != kPngSignature) fail("bad signature");
  std::size_t at = 8;
  bool idat = false;
  std::string last = "signature";
  for (int index = 0;; ++index) {
    if (size - at < 8)
      fail(at == size ? "no IEND chunk after " + last : "chunk header truncated after " + last);
    const std::uint32_t length = BigEndian32(b + at);
    const std::string type = EscapeForMessage(std::string_view(bytes).substr(at + 4, 4));
    if (index == 0 && type != "IHDR") fail("first chunk is " + type + ", expected IHDR");
    if (length > 0x7FFFFFFFu || length > size - at - 8 || size - at - 8 - length < 4) {
      fail("chunk " + type + " truncated");
    }
    const std::uint32_t stored = BigEndian32(b + at + 8 + length);
    if (Crc32(b + at + 4, 4 + std::size_t{length}) != stored) fail("chunk " + type + " has a bad CRC");
    at += 12 + std::size_t{length};
    idat = idat || type == "IDAT";
    last = type;
    if (type == "IEND") break;
  }
  if (!idat) fail("no IDAT chunk");
}

// cv::imread, except that a PNG is read into memory and its chunks checked first.
cv::Mat ReadImage(const fs::path& path, int flags) {
  if (!HasPngSignature(path)) return cv::imread(path.string(), flags);
  const std::string bytes = ReadFileToString(path);
  CheckPngChunks(bytes, path);
  const cv::Mat buffer(1, static_cast<int>(bytes.size()), CV_8UC1, const_cast<char*>(bytes.data()));
  return cv::imdecode(buffer, flags);
}

// "16-bit unsigned" for CV_16U and so on, for messages.
std::string DepthTypeName(int depth) {
  switch (depth) {
    case CV_8U: return "8-bit unsigned";
    case CV_8S: return "8-bit signed";
    case CV_16U: return "16-bit unsigned";
    case CV_16S: return "16-bit signed";
    case CV_32S: return "32-bit signed";
    case CV_32F: return "32-bit float";
    case CV_64F: return "64-bit float";
    default: return "OpenCV depth " + std::to_string(depth);
  }
}

}  // namespace

int CornellIdFromName(const std::string& name) {
  if (name.size() < 7 || name.compare(0, 3, "pcd") != 0) return -1;
  for (int i = 3; i < 7; ++i) {
    if (!std::isdigit(static_cast<unsigned char>(name[i]))) return -1;
  }
  return std::stoi(name.substr(3, 4));
}

RectangleFile ParseCornellRectangles(const std::string& text, const std::string& what) {
  RectangleFile out;
  std::istringstream in(text);
  std::string raw;
  int line_no = 0;
  Corners corners;
  int n = 0;
  int first_line_of_rect = 0;
  while (std::getline(in, raw)) {
    ++line_no;
    const std::string line = Trim(raw);
    if (line.empty()) continue;
    double x = 0, y = 0;
    GRASPKIT_CHECK_DATA(ParseTwoNumbers(line, &x, &y), what, ":", line_no,
                        ": expected two decimal numbers \"x y\" (or NaN), got ", QuoteForMessage(line));
    GRASPKIT_CHECK_DATA(InRange(x) && InRange(y), what, ":", line_no,
                        ": coordinate out of range (|x|, |y| <= ", kMaxCoordinatePx, " px) in ",
                        QuoteForMessage(line));
    if (n == 0) first_line_of_rect = line_no;
    corners[n++] = Eigen::Vector2d(x, y);
    if (n == 4) {
      n = 0;
      bool finite = true;
      for (const auto& c : corners) finite = finite && c.allFinite();
      if (!finite) {
        ++out.skipped_nan;
        continue;
      }
      const Grasp g = Grasp::FromCorners(corners);
      GRASPKIT_CHECK_DATA(std::isfinite(g.w) && std::isfinite(g.h), what, ": the rectangle starting at line ",
                          first_line_of_rect, " has a non-finite size (w=", g.w, ", h=", g.h, ")");
      out.grasps.push_back(g);
    }
  }
  GRASPKIT_CHECK_DATA(n == 0, what, ": the rectangle starting at line ", first_line_of_rect, " has ", n,
                      " corner line(s), expected 4");
  return out;
}

RectangleFile ReadCornellRectangles(const fs::path& path) {
  return ParseCornellRectangles(ReadFileToString(path), path.string());
}

namespace {

// The pcdXXXXr.png files of one folder with their ids, in directory order.
std::vector<std::pair<int, fs::path>> RgbImagesIn(const fs::path& folder) {
  std::vector<std::pair<int, fs::path>> found;
  for (const auto& entry : fs::directory_iterator(folder)) {
    const std::string file = entry.path().filename().string();
    if (!entry.is_regular_file() || file.size() != 12 || file.compare(7, 5, "r.png") != 0) continue;
    const int id = CornellIdFromName(file);
    if (id >= 0) found.emplace_back(id, entry.path());
  }
  return found;
}

}  // namespace

std::vector<fs::path> ListCornellImages(const fs::path& dir) {
  std::error_code ec;
  GRASPKIT_CHECK_DATA(fs::is_directory(dir, ec), "not a folder: ", dir.string());
  std::vector<std::pair<int, fs::path>> found = RgbImagesIn(dir);
  GRASPKIT_CHECK_DATA(!found.empty(), dir.string(), ": no pcdNNNNr.png image");
  std::sort(found.begin(), found.end());
  std::vector<fs::path> images;
  for (auto& [id, path] : found) images.push_back(std::move(path));
  return images;
}

std::vector<CornellSample> ScanCornell(const fs::path& root) {
  std::error_code ec;
  GRASPKIT_CHECK_DATA(fs::is_directory(root, ec), "not a folder: ", root.string());
  std::vector<fs::path> folders{root};
  for (const auto& entry : fs::directory_iterator(root)) {
    const std::string name = entry.path().filename().string();
    if (entry.is_directory() && !name.empty() &&
        std::all_of(name.begin(), name.end(), [](unsigned char c) { return std::isdigit(c); })) {
      folders.push_back(entry.path());
    }
  }
  std::map<int, CornellSample> by_id;
  for (const fs::path& folder : folders) {
    for (const auto& [id, rgb] : RgbImagesIn(folder)) {
      CornellSample s;
      s.name = rgb.filename().string().substr(0, 7);
      s.id = id;
      s.rgb = rgb;
      s.positive = folder / (s.name + "cpos.txt");
      GRASPKIT_CHECK_DATA(fs::is_regular_file(s.positive, ec), s.rgb.string(), " has no label file ",
                          s.positive.filename().string());
      const fs::path depth = folder / (s.name + "d.tiff");
      if (fs::is_regular_file(depth, ec)) s.depth = depth;
      const fs::path neg = folder / (s.name + "cneg.txt");
      if (fs::is_regular_file(neg, ec)) s.negative = neg;
      const auto [it, inserted] = by_id.emplace(id, s);
      GRASPKIT_CHECK_DATA(inserted, "image id ", s.name, " appears twice: ", it->second.rgb.string(), " and ",
                          s.rgb.string());
    }
  }
  GRASPKIT_CHECK_DATA(!by_id.empty(), "no Cornell samples (pcdXXXXr.png with pcdXXXXcpos.txt) under ",
                      root.string());
  std::vector<CornellSample> out;
  out.reserve(by_id.size());
  for (auto& [id, s] : by_id) out.push_back(std::move(s));
  return out;
}

std::vector<CornellSample> ScanCornellFolders(const std::vector<fs::path>& roots) {
  GRASPKIT_CHECK_DATA(!roots.empty(), "no Cornell folder given");
  std::vector<CornellSample> out;
  std::map<std::string, fs::path> seen;  // name → its image
  for (const fs::path& root : roots) {
    for (CornellSample& s : ScanCornell(root)) {
      const auto [it, inserted] = seen.emplace(s.name, s.rgb);
      GRASPKIT_CHECK_DATA(inserted, "image id ", s.name, " appears twice: ", it->second.string(), " and ",
                          s.rgb.string());
      out.push_back(std::move(s));
    }
  }
  return out;
}

CornellLabels LoadLabels(const CornellSample& sample) {
  CornellLabels labels;
  RectangleFile pos = ReadCornellRectangles(sample.positive);
  labels.positive = std::move(pos.grasps);
  labels.skipped_nan = pos.skipped_nan;
  if (!sample.negative.empty()) {
    RectangleFile neg = ReadCornellRectangles(sample.negative);
    labels.negative = std::move(neg.grasps);
    labels.skipped_nan += neg.skipped_nan;
  }
  return labels;
}

cv::Mat ReadRgbImage(const fs::path& path) {
  std::error_code ec;
  GRASPKIT_CHECK_DATA(fs::is_regular_file(path, ec), "image not found: ", path.string());
  cv::Mat img = ReadImage(path, cv::IMREAD_COLOR);
  GRASPKIT_CHECK_DATA(!img.empty(), "cannot decode image ", path.string());
  return img;
}

cv::Mat ReadDepthImage(const fs::path& path, cv::Size expected_size, const DepthReadOptions& options) {
  GRASPKIT_CHECK_ARG(options.scale == 0 || (std::isfinite(options.scale) && options.scale > 0),
                     "depth scale must be finite and > 0 (metres per unit), got ", options.scale);
  std::error_code ec;
  GRASPKIT_CHECK_DATA(fs::is_regular_file(path, ec), "depth image not found: ", path.string());
  cv::Mat depth = ReadImage(path, cv::IMREAD_UNCHANGED);
  GRASPKIT_CHECK_DATA(!depth.empty(), "cannot decode depth image ", path.string());
  if (depth.type() == CV_16UC1) {
    GRASPKIT_CHECK_DATA(options.scale > 0, path.string(), ": 16-bit depth needs ", options.scale_name,
                        " (metres per unit, e.g. 0.001 for millimetres)");
  } else {
    GRASPKIT_CHECK_DATA(depth.type() == CV_32FC1, path.string(),
                        ": expected single-channel float32 depth (metres) or single-channel 16-bit depth, got ",
                        depth.channels(), " channel(s) of ", DepthTypeName(depth.depth()));
  }
  if (!expected_size.empty()) {
    GRASPKIT_CHECK_DATA(depth.size() == expected_size, path.string(), " is ", depth.cols, "x", depth.rows,
                        ", expected ", expected_size.width, "x", expected_size.height);
  }
  if (depth.type() == CV_16UC1 || options.scale > 0) {
    // 0 (no reading) stays 0 and NaN stays NaN.
    cv::Mat metres;
    depth.convertTo(metres, CV_32F, options.scale);
    return metres;
  }
  return depth;
}

DepthImageStats CheckDepthImage(const cv::Mat& depth_m) {
  GRASPKIT_CHECK_ARG(!depth_m.empty() && depth_m.type() == CV_32FC1,
                     "depth image must be non-empty CV_32FC1 metres, got ", depth_m.cols, "x", depth_m.rows,
                     " of OpenCV type ", depth_m.type());
  DepthImageStats st;
  st.pixels = static_cast<long>(depth_m.total());
  std::vector<double> valid;
  valid.reserve(depth_m.total());
  for (int r = 0; r < depth_m.rows; ++r) {
    const float* row = depth_m.ptr<float>(r);
    for (int c = 0; c < depth_m.cols; ++c) {
      if (std::isfinite(row[c]) && row[c] > 0) valid.push_back(row[c]);
    }
  }
  st.invalid = st.pixels - static_cast<long>(valid.size());
  st.invalid_fraction = static_cast<double>(st.invalid) / static_cast<double>(st.pixels);
  if (!valid.empty()) st.median_valid_m = Median(std::move(valid));
  return st;
}

std::string CheckDepthPlausible(const DepthImageStats& stats, const std::string& what,
                                const DepthReadOptions& options) {
  GRASPKIT_CHECK_DATA(stats.median_valid_m.has_value(), what, ": no valid depth (all ", stats.pixels,
                      " pixels are 0, negative or not finite)");
  const double median = *stats.median_valid_m;
  if (!(median > kMinPlausibleDepthM && median < kMaxPlausibleDepthM)) {
    const double scale = options.scale > 0 ? options.scale : 1.0;
    // The power of ten that brings the median nearest 1 m.
    const double factor = std::pow(10.0, std::round(-std::log10(median)));
    throw DataError(internal::Concat(what, ": median depth ", median, " m at depth scale ", scale,
                                     " (metres per unit): is ", options.scale_name, " right? ", scale * factor,
                                     " would make it ", median * factor, " m (0.001 converts millimetres)"));
  }
  if (stats.invalid_fraction > 0.5) {
    return internal::Concat(what, ": ", std::lround(100 * stats.invalid_fraction), "% of the ", stats.pixels,
                            " depth pixels are 0, negative or not finite; grasps there get no depth");
  }
  return "";
}

cv::Mat ReadRgb(const CornellSample& sample) { return ReadRgbImage(sample.rgb); }

cv::Mat ReadDepth(const CornellSample& sample, cv::Size expected_size) {
  GRASPKIT_CHECK_DATA(!sample.depth.empty(), sample.name, " has no depth image (", sample.name, "d.tiff)");
  return ReadDepthImage(sample.depth, expected_size);
}

}  // namespace graspkit
