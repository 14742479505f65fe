#include "graspkit/data/cornell.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <map>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

#include "graspkit/core/error.h"
#include "graspkit/core/file_io.h"

namespace graspkit {
namespace fs = std::filesystem;
namespace {

std::string Trim(const std::string& s) {
  size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return s.substr(b, e - b);
}

// Parses exactly two numbers ("NaN" allowed) separated by whitespace.
bool ParseTwoNumbers(const std::string& line, double* x, double* y) {
  const char* p = line.c_str();
  char* end = nullptr;
  *x = std::strtod(p, &end);
  if (end == p) return false;
  p = end;
  *y = std::strtod(p, &end);
  if (end == p) return false;
  for (p = end; *p; ++p) {
    if (!std::isspace(static_cast<unsigned char>(*p))) return false;
  }
  return true;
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
                        ": expected two numbers \"x y\", got \"", line, "\"");
    GRASPKIT_CHECK_DATA(!std::isinf(x) && !std::isinf(y), what, ":", line_no, ": coordinate out of range in \"",
                        line, "\"");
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
      out.grasps.push_back(Grasp::FromCorners(corners));
    }
  }
  GRASPKIT_CHECK_DATA(n == 0, what, ": the rectangle starting at line ", first_line_of_rect, " has ", n,
                      " corner line(s), expected 4");
  return out;
}

RectangleFile ReadCornellRectangles(const fs::path& path) {
  return ParseCornellRectangles(ReadFileToString(path), path.string());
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
    for (const auto& entry : fs::directory_iterator(folder)) {
      const std::string file = entry.path().filename().string();
      if (!entry.is_regular_file() || file.size() != 12 || file.compare(7, 5, "r.png") != 0) continue;
      const int id = CornellIdFromName(file);
      if (id < 0) continue;
      CornellSample s;
      s.name = file.substr(0, 7);
      s.id = id;
      s.rgb = entry.path();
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
  cv::Mat img = cv::imread(path.string(), cv::IMREAD_COLOR);
  GRASPKIT_CHECK_DATA(!img.empty(), "cannot decode image ", path.string());
  return img;
}

cv::Mat ReadDepthImage(const fs::path& path, cv::Size expected_size) {
  std::error_code ec;
  GRASPKIT_CHECK_DATA(fs::is_regular_file(path, ec), "depth image not found: ", path.string());
  cv::Mat depth = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  GRASPKIT_CHECK_DATA(!depth.empty(), "cannot decode depth image ", path.string());
  GRASPKIT_CHECK_DATA(depth.type() == CV_32FC1, path.string(),
                      ": expected single-channel float32 depth in metres, got ", depth.channels(),
                      " channel(s) of OpenCV depth ", depth.depth());
  if (!expected_size.empty()) {
    GRASPKIT_CHECK_DATA(depth.size() == expected_size, path.string(), " is ", depth.cols, "x", depth.rows,
                        ", expected ", expected_size.width, "x", expected_size.height);
  }
  return depth;
}

cv::Mat ReadRgb(const CornellSample& sample) { return ReadRgbImage(sample.rgb); }

cv::Mat ReadDepth(const CornellSample& sample, cv::Size expected_size) {
  GRASPKIT_CHECK_DATA(!sample.depth.empty(), sample.name, " has no depth image (", sample.name, "d.tiff)");
  return ReadDepthImage(sample.depth, expected_size);
}

}  // namespace graspkit
