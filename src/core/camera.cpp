#include "graspkit/core/camera.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "graspkit/core/error.h"
#include "graspkit/core/stats.h"

namespace graspkit {

void CameraIntrinsics::Validate() const {
  GRASPKIT_CHECK_ARG(std::isfinite(fx) && fx > 0, "camera fx must be finite and > 0, got ", fx);
  GRASPKIT_CHECK_ARG(std::isfinite(fy) && fy > 0, "camera fy must be finite and > 0, got ", fy);
  GRASPKIT_CHECK_ARG(std::isfinite(cx), "camera cx must be finite, got ", cx);
  GRASPKIT_CHECK_ARG(std::isfinite(cy), "camera cy must be finite, got ", cy);
  GRASPKIT_CHECK_ARG(width > 0, "camera width must be > 0, got ", width);
  GRASPKIT_CHECK_ARG(height > 0, "camera height must be > 0, got ", height);
  const size_t n = distortion.size();
  GRASPKIT_CHECK_ARG(n == 0 || n == 4 || n == 5 || n == 8,
                     "camera distortion must hold 4, 5 or 8 coefficients (OpenCV's order), got ", n);
  for (size_t i = 0; i < n; ++i) {
    GRASPKIT_CHECK_ARG(std::isfinite(distortion[i]), "camera distortion coefficient ", i, " is not finite");
  }
}

DepthReading RobustDepthAt(const DepthImageView& depth, double u, double v,
                           const DepthWindowParams& params) {
  GRASPKIT_CHECK_ARG(depth.data != nullptr && depth.width > 0 && depth.height > 0,
                     "depth image is empty (", depth.width, "x", depth.height, ")");
  GRASPKIT_CHECK_ARG(std::isfinite(u) && std::isfinite(v), "pixel is not finite: (", u, ", ", v, ")");
  const int col = static_cast<int>(std::lround(u));
  const int row = static_cast<int>(std::lround(v));
  GRASPKIT_CHECK_ARG(col >= 0 && col < depth.width && row >= 0 && row < depth.height, "pixel (", u,
                     ", ", v, ") lies outside the ", depth.width, "x", depth.height, " depth image");
  GRASPKIT_CHECK_ARG(params.half_window_px >= 0, "depth window half-size must be >= 0, got ",
                     params.half_window_px);
  GRASPKIT_CHECK_ARG(params.min_depth_m >= 0 && params.max_depth_m > params.min_depth_m,
                     "depth range must satisfy 0 <= min < max, got [", params.min_depth_m, ", ",
                     params.max_depth_m, "]");
  // A window larger than the image is the whole image; clamping first keeps the arithmetic in range.
  const int r = std::min(params.half_window_px, std::max(depth.width, depth.height));
  std::vector<float> valid;
  valid.reserve(static_cast<size_t>(std::min(2 * r + 1, depth.width)) *
                static_cast<size_t>(std::min(2 * r + 1, depth.height)));
  DepthReading out;
  for (int y = std::max(0, row - r); y <= std::min(depth.height - 1, row + r); ++y) {
    for (int x = std::max(0, col - r); x <= std::min(depth.width - 1, col + r); ++x) {
      ++out.window_pixels;
      const float z = depth.at(x, y);
      if (std::isfinite(z) && z > params.min_depth_m && z <= params.max_depth_m) valid.push_back(z);
    }
  }
  out.valid_pixels = static_cast<int>(valid.size());
  if (valid.empty()) return out;
  out.depth_m = Median(std::vector<double>(valid.begin(), valid.end()));
  return out;
}

Eigen::Vector3d Deproject(const CameraIntrinsics& K, double u, double v, double z_m) {
  GRASPKIT_CHECK_ARG(std::isfinite(z_m) && z_m > 0, "depth must be finite and > 0, got ", z_m);
  GRASPKIT_CHECK_ARG(std::isfinite(u) && std::isfinite(v), "pixel is not finite: (", u, ", ", v, ")");
  return {(u - K.cx) / K.fx * z_m, (v - K.cy) / K.fy * z_m, z_m};
}

Eigen::Vector2d Project(const CameraIntrinsics& K, const Eigen::Vector3d& p_C) {
  GRASPKIT_CHECK_ARG(p_C.allFinite() && p_C.z() > 0, "point (", p_C.x(), ", ", p_C.y(), ", ",
                     p_C.z(), ") is not in front of the camera");
  return {K.fx * p_C.x() / p_C.z() + K.cx, K.fy * p_C.y() / p_C.z() + K.cy};
}

}  // namespace graspkit
