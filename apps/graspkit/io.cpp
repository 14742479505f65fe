#include <cstdio>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>

#include <opencv2/imgcodecs.hpp>

#include "commands.h"
#include "graspkit/config/json_config.h"
#include "graspkit/core/error.h"

namespace graspkit::cli {

std::string ReadTextFile(const std::filesystem::path& path) {
  std::error_code ec;
  GRASPKIT_CHECK_DATA(std::filesystem::exists(path, ec), "file not found: ", path.string());
  GRASPKIT_CHECK_DATA(std::filesystem::is_regular_file(path, ec), "not a regular file: ", path.string());
  std::ifstream in(path, std::ios::binary);
  GRASPKIT_CHECK_DATA(in.good(), "cannot open ", path.string());
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

nlohmann::json ReadJsonFile(const std::filesystem::path& path) {
  return ParseJson(ReadTextFile(path), path.string());
}

void WriteTextFileAtomic(const std::filesystem::path& path, const std::string& text) {
  std::filesystem::path tmp = path;
  tmp += ".tmp-" + std::to_string(std::random_device{}());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    GRASPKIT_CHECK_DATA(out.good(), "cannot write ", path.string());
    out << text;
    out.close();
    if (!out) {
      std::filesystem::remove(tmp);
      throw DataError("cannot write " + path.string());
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp);
    throw DataError("cannot write " + path.string() + ": " + ec.message());
  }
}

void WriteImageAtomic(const std::filesystem::path& path, const cv::Mat& image) {
  std::vector<uchar> bytes;
  bool ok = false;
  try {
    ok = cv::imencode(path.extension().string(), image, bytes);
  } catch (const cv::Exception&) {
    ok = false;
  }
  GRASPKIT_CHECK_DATA(ok, "cannot encode an image as \"", path.extension().string(), "\" for ", path.string(),
                      " (use .png, .tiff or .jpg)");
  WriteTextFileAtomic(path, std::string(bytes.begin(), bytes.end()));
}

void PrintJson(const nlohmann::json& j) { std::cout << j.dump(2) << std::endl; }

}  // namespace graspkit::cli
