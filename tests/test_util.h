#pragma once
// Small fixtures the tests write themselves: a scratch folder (temp_dir.h), Cornell-style samples.
#include <filesystem>
#include <fstream>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "temp_dir.h"

namespace graspkit::test {

inline std::string SampleName(int id) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "pcd%04d", id);
  return buf;
}

// Writes a 64×48 sample: r.png, two positive rectangles (CRLF), and with `full` a depth of
// 0.7 m and one negative rectangle.
inline void WriteSample(const std::filesystem::path& dir, int id, bool full) {
  const std::string n = SampleName(id);
  cv::imwrite((dir / (n + "r.png")).string(), cv::Mat(48, 64, CV_8UC3, cv::Scalar(90, 120, 150)));
  std::ofstream(dir / (n + "cpos.txt")) << "10 20 \r\n30 20\r\n30 26\r\n10 26\r\n40 10\r\n40 30\r\n44 30\r\n44 10\r\n";
  if (full) {
    cv::imwrite((dir / (n + "d.tiff")).string(), cv::Mat(48, 64, CV_32FC1, cv::Scalar(0.7)));
    std::ofstream(dir / (n + "cneg.txt")) << "0 0\n5 0\n5 5\n0 5\n";
  }
}

}  // namespace graspkit::test
