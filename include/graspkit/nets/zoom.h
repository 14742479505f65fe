#pragma once
/// @file
/// Coarse to fine: the detector runs on the whole image, then once more on a window of the input's
/// own pixels around its best grasp, and the window's grasps, mapped back, lead the ranking. A
/// 640×480 frame reaches the 320×240 canvas at scale 0.5, where a jaw is 4-27 px; the window
/// reaches it at about 1×, the scale of Cornell's 224×224 crops, on which the detector does best.
/// The window is placed by the first pass, never by a label. The stage-2 outputs (object
/// probability, object boxes) are the whole image's. No LibTorch here.

#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "graspkit/core/grasp.h"
#include "graspkit/nets/grasp_detector.h"

namespace graspkit::nets {

/// How the two passes' grasps are combined.
enum class ZoomMode {
  kNone,     ///< One pass (the detector unchanged).
  kReplace,  ///< The window's grasps first, then the whole image's that repeat none of them.
  kPool,     ///< Both passes pooled by agreement, as test-time augmentation's views (2 views).
};

/// "none", "replace", "pool". @throws std::invalid_argument for another name (names it).
ZoomMode ParseZoomMode(const std::string& name);
std::string ToString(ZoomMode mode);

struct ZoomParams {
  ZoomMode mode = ZoomMode::kNone;
  /// The window's side in input pixels (square; clipped to the image). @pre ≥ 32.
  int window = 224;
  /// Zoom only when the window reaches the canvas at least this many times the scale of the whole
  /// image (smaller images, such as the crops, get one pass). @pre ≥ 1.
  double min_gain = 1.5;
  /// @throws std::invalid_argument naming the bad field.
  void Validate() const;
};

/// The `window` × `window` square around (x, y), moved inside an image of `size` (and clipped to
/// it where the image is smaller); a non-finite coordinate is the image's centre.
cv::Rect ZoomWindow(double x, double y, cv::Size size, int window);

/// Combines the whole image's ranked grasps with the window's (already in the image's pixels) by
/// `mode`; at most `max_count` (0: no limit). kReplace: the window's, then the whole image's that
/// repeat none of them (core/top_k.h IsNearDuplicate), their scores scaled (order kept) to below
/// half the window's lowest, so that choosing by score agrees with the order. kPool:
/// PoolAugmentedGrasps of the two.
/// @throws std::invalid_argument for kNone.
std::vector<Grasp> CombineZoomedGrasps(const std::vector<Grasp>& whole, const std::vector<Grasp>& window, ZoomMode mode,
                                       int max_count);

/// `detector` with the second, zoomed pass; kNone gives `detector` back unchanged.
/// @throws std::invalid_argument for a null detector or bad params.
std::unique_ptr<GraspDetector> WithZoom(std::unique_ptr<GraspDetector> detector, const ZoomParams& params);

}  // namespace graspkit::nets
