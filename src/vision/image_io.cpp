#include "graspkit/vision/image_io.h"

#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "graspkit/core/error.h"
#include "graspkit/core/file_io.h"

namespace graspkit {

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
