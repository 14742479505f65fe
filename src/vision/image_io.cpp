#include "graspkit/vision/image_io.h"

#include <algorithm>
#include <cctype>
#include <stdexcept>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "graspkit/core/error.h"
#include "graspkit/core/file_io.h"

namespace graspkit {
namespace fs = std::filesystem;

void CheckImageOutput(const std::string& flag, const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  for (const char* known : {".png", ".tiff", ".tif", ".jpg", ".jpeg"}) {
    if (ext == known) return CheckOutputFile(path);
  }
  throw std::invalid_argument(flag + ": " + path.string() + " is not an image file name (use .png, .tiff, .tif, .jpg or .jpeg)");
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
  WriteFileAtomic(path, std::string(bytes.begin(), bytes.end()));
}

}  // namespace graspkit
