#pragma once
/// @file
/// SPEC §3's background suppression: RGB differencing against an image of the empty scene, and
/// the background painted over.

#include <opencv2/core.hpp>

namespace graspkit::vision {

/// SPEC §3's background suppression.
struct BackgroundParams {
  double threshold = 30.0;  ///< Foreground when a channel differs by more than this (0-255). @pre ≥ 0.
  int opening_px = 5;       ///< Opening kernel (ellipse); ≤ 1 = none. @pre ≥ 0.
};

/// RGB background differencing (§2, ref 14): a pixel is foreground when some channel differs from
/// the background image by more than `threshold`; a morphological opening then removes the
/// speckle. Shadows are not removed (the paper says so too).
/// @returns CV_8UC1, 255 = foreground, 0 = background.
/// @throws DataError when an image is empty or not CV_8UC3, or the sizes differ ("background is
///   640x480, image is 320x240").
/// @throws std::invalid_argument for a negative threshold or opening.
cv::Mat BackgroundDifferenceMask(const cv::Mat& bgr, const cv::Mat& background,
                                 const BackgroundParams& p = {});

/// A copy of `bgr` with the background (mask == 0) set to `fill`.
/// @throws std::invalid_argument when `bgr` is not CV_8UC3, `mask` not CV_8UC1, or they differ in
///   size.
cv::Mat ApplyForegroundMask(const cv::Mat& bgr, const cv::Mat& mask, const cv::Scalar& fill);

}  // namespace graspkit::vision
