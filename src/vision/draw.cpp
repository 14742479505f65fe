#include "graspkit/vision/draw.h"

#include <cmath>

#include <opencv2/imgproc.hpp>

#include "graspkit/core/error.h"

namespace graspkit {

void DrawGrasps(cv::Mat& image, const std::vector<Grasp>& grasps, const DrawStyle& style) {
  GRASPKIT_CHECK_ARG(!image.empty() && image.type() == CV_8UC3,
                     "expected a non-empty 8-bit 3-channel image, got ", image.cols, "x", image.rows,
                     " of OpenCV type ", image.type());
  GRASPKIT_CHECK_ARG(style.thickness_px >= 1, "line thickness must be >= 1, got ", style.thickness_px);
  auto pt = [](const Eigen::Vector2d& p) { return cv::Point2d(p.x(), p.y()); };
  // Sub-pixel drawing: OpenCV takes fixed-point coordinates with `shift` fractional bits.
  constexpr int kShift = 4;
  auto fixed = [&](const Eigen::Vector2d& p) {
    return cv::Point(static_cast<int>(std::lround(p.x() * (1 << kShift))),
                     static_cast<int>(std::lround(p.y() * (1 << kShift))));
  };
  for (const Grasp& g : grasps) {
    if (!g.IsFinite()) continue;
    const Corners c = g.ToCorners();
    // Edges 0→1 and 2→3 run along the opening; 1→2 and 3→0 are the jaw plates.
    cv::line(image, fixed(c[0]), fixed(c[1]), style.opening_bgr, style.thickness_px, cv::LINE_AA, kShift);
    cv::line(image, fixed(c[2]), fixed(c[3]), style.opening_bgr, style.thickness_px, cv::LINE_AA, kShift);
    cv::line(image, fixed(c[1]), fixed(c[2]), style.jaw_bgr, style.thickness_px, cv::LINE_AA, kShift);
    cv::line(image, fixed(c[3]), fixed(c[0]), style.jaw_bgr, style.thickness_px, cv::LINE_AA, kShift);
    if (style.draw_centre) {
      cv::circle(image, pt(Eigen::Vector2d(g.x, g.y)), style.thickness_px, style.jaw_bgr, cv::FILLED);
    }
  }
}

}  // namespace graspkit
