#pragma once
/// @file
/// Drawing grasp rectangles as the paper draws them: red lines for the two jaw plates, blue
/// lines for the opening.

#include <vector>

#include <opencv2/core.hpp>

#include "graspkit/core/grasp.h"

namespace graspkit {

struct DrawStyle {
  int thickness_px = 2;                  ///< @pre ≥ 1.
  cv::Scalar jaw_bgr{0, 0, 255};         ///< Red.
  cv::Scalar opening_bgr{255, 0, 0};     ///< Blue.
  bool draw_centre = true;
};

/// Draws each grasp on `image` (8-bit, 3 channels) in place. Non-finite grasps are skipped.
/// @throws std::invalid_argument when the image is empty or not 8-bit 3-channel.
void DrawGrasps(cv::Mat& image, const std::vector<Grasp>& grasps, const DrawStyle& style = {});

}  // namespace graspkit
