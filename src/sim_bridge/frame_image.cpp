#include "graspkit/sim_bridge/frame_image.h"

#include <cstring>

#include "graspkit/core/file_io.h"

#include <nlohmann/json.hpp>

#include "graspkit/config/json_config.h"
#include "graspkit/core/error.h"
#include "graspkit/vision/draw.h"
#include "graspkit/vision/image_io.h"

namespace graspkit::sim {
namespace {
void CheckFrame(const RenderedFrame& f) {
  const size_t n = static_cast<size_t>(f.width) * static_cast<size_t>(f.height);
  GRASPKIT_CHECK_ARG(f.width > 0 && f.height > 0 && f.rgb.size() == 3 * n && f.depth_m.size() == n &&
                         f.segmentation.size() == n,
                     "rendered frame buffers do not match its ", f.width, "x", f.height, " size");
}
}  // namespace

cv::Mat BgrImageOf(const RenderedFrame& f) {
  CheckFrame(f);
  cv::Mat bgr(f.height, f.width, CV_8UC3);
  const std::uint8_t* src = f.rgb.data();
  for (int r = 0; r < f.height; ++r) {
    auto* row = bgr.ptr<cv::Vec3b>(r);
    for (int c = 0; c < f.width; ++c, src += 3) row[c] = cv::Vec3b(src[2], src[1], src[0]);
  }
  return bgr;
}

cv::Mat DepthImageOf(const RenderedFrame& f) {
  CheckFrame(f);
  cv::Mat depth(f.height, f.width, CV_32FC1);
  std::memcpy(depth.data, f.depth_m.data(), f.depth_m.size() * sizeof(float));
  return depth;
}

cv::Mat LabelImageOf(const RenderedFrame& f) {
  CheckFrame(f);
  cv::Mat labels(f.height, f.width, CV_8UC1);
  std::memcpy(labels.data, f.segmentation.data(), f.segmentation.size());
  return labels;
}

std::vector<std::filesystem::path> WriteFrameFolder(const std::filesystem::path& dir, const RenderedFrame& f,
                                                    const CameraIntrinsics& K, const Eigen::Isometry3d& X_BC,
                                                    const Grasp& grasp) {
  const cv::Mat bgr = BgrImageOf(f);
  cv::Mat drawn = bgr.clone();
  DrawGrasps(drawn, {grasp});
  std::filesystem::create_directories(dir);
  WriteImageAtomic(dir / "r.png", bgr);
  WriteImageAtomic(dir / "d.tiff", DepthImageOf(f));
  WriteImageAtomic(dir / "mask.png", LabelImageOf(f));
  WriteImageAtomic(dir / "grasp.png", drawn);
  WriteFileAtomic(dir / "camera.json", IntrinsicsToJson(K).dump(2) + "\n");
  WriteFileAtomic(dir / "X_BC.json", HandEyeToJson(X_BC).dump(2) + "\n");
  WriteFileAtomic(dir / "grasp.json", GraspToJson(grasp).dump(2) + "\n");
  std::vector<std::filesystem::path> written;
  for (const char* n : {"r.png", "d.tiff", "mask.png", "grasp.png", "camera.json", "X_BC.json", "grasp.json"}) {
    written.push_back(dir / n);
  }
  return written;
}

}  // namespace graspkit::sim
