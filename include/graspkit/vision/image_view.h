#pragma once
/// @file
/// Views of OpenCV images as the core layer's plain types (no copy).

#include <opencv2/core.hpp>

#include "graspkit/core/camera.h"

namespace graspkit {

/// A DepthImageView over a CV_32FC1 image (metres). The view borrows `depth`'s memory: keep the
/// cv::Mat alive while the view is used.
/// @throws std::invalid_argument when `depth` is empty or not CV_32FC1.
DepthImageView ViewOfDepth(const cv::Mat& depth);

}  // namespace graspkit
