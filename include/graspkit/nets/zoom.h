#pragma once
/// @file
/// Coarse to fine: the detector runs on the whole image, then once more on a window of the input's
/// own pixels around its best grasp, and the two passes' grasps are pooled. The window follows the
/// scale of the image and of its objects, so the setting is safe at any image size:
/// - its side is `window_per_object` × the long side of the R-CenterNet object box nearest the best
///   grasp (2.1: a 224 px window on Cornell's 640×480 frames, whose boxes' median long side is
///   107.7 px), so twice the image gives twice the window;
/// - it is never magnified beyond the crops' own scale (a 224 px crop on the 240 px canvas):
///   pixels are not invented, and a 224×224 crop gets one pass;
/// - the second pass runs only when the window magnifies the image at least `min_gain` times, so
///   an image whose objects already fill the canvas gets one pass.
/// Without object boxes (a model without the R-CenterNet head) the side is the smallest one, the
/// crops' scale. The window is placed by the first pass, never by a label. The stage-2 outputs
/// (object probability, object boxes) are the whole image's. No LibTorch here.

#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "graspkit/core/grasp.h"
#include "graspkit/core/rotated_box.h"
#include "graspkit/nets/grasp_detector.h"

namespace graspkit::nets {

/// Whether a second pass runs, and how the two passes' grasps are combined.
enum class ZoomMode {
  kNone,  ///< One pass (the detector unchanged).
  kPool,  ///< Both passes pooled by agreement, as test-time augmentation's views (2 views).
};

/// "none", "pool". @throws std::invalid_argument for another name (names it).
ZoomMode ParseZoomMode(const std::string& name);
std::string ToString(ZoomMode mode);

struct ZoomParams {
  ZoomMode mode = ZoomMode::kNone;
  /// The window's side over the long side of the object box nearest the best grasp. @pre > 0.
  double window_per_object = 2.1;
  /// The most the window is magnified onto the canvas: 240 / 224, a Cornell crop's. @pre > 0.
  double max_magnification = 240.0 / 224.0;
  /// Zoom only when the window reaches the canvas at least this many times the scale of the whole
  /// image. @pre ≥ 1.
  double min_gain = 1.5;
  /// @throws std::invalid_argument naming the bad field.
  void Validate() const;
};

/// The name a scored result records for the zoom: "none", or "pool" with its rule
/// ("pool-obj2.1"; "-g2" is appended when min_gain is not the default's).
std::string ZoomName(const ZoomParams& params);

/// The window's side in input pixels after a first pass whose best grasp is `best` and whose
/// object boxes are `boxes`, for the network canvas `canvas`: `window_per_object` × the long side
/// of the box whose centre is nearest the best grasp's, and at least the side that
/// `max_magnification` allows (224 px on a 320×240 canvas).
int ZoomWindowSide(const Grasp& best, const std::vector<RotatedBox>& boxes, cv::Size canvas, const ZoomParams& params);

/// The `window` × `window` square around (x, y), moved inside an image of `size` (and clipped to
/// it where the image is smaller); a non-finite coordinate is the image's centre.
cv::Rect ZoomWindow(double x, double y, cv::Size size, int window);

/// Pools the whole image's ranked grasps with the window's (already in the image's pixels), as
/// test-time augmentation pools its views (PoolAugmentedGrasps); at most `max_count` (0: no limit).
std::vector<Grasp> CombineZoomedGrasps(const std::vector<Grasp>& whole, const std::vector<Grasp>& window, int max_count);

/// `detector` with the second, zoomed pass; kNone gives `detector` back unchanged.
/// @throws std::invalid_argument for a null detector or bad params.
std::unique_ptr<GraspDetector> WithZoom(std::unique_ptr<GraspDetector> detector, const ZoomParams& params);

}  // namespace graspkit::nets
