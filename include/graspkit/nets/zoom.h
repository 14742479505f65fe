#pragma once
/// @file
/// Coarse to fine: the detector runs on the whole image, then once more on a window of the input's
/// own pixels around its best grasp, and the two passes' grasps are pooled. The window is sized
/// by the grasps the first pass found, so that they reach the canvas at the scale of the training
/// crops (Cornell's 224×224 crops, whose median opening is 31.6 px: a side of 7.1 openings), on
/// which the detector does best. A 640×480 Cornell frame (openings about 32 px) gets a window of
/// about 224 px; an image whose objects already fill the canvas at that scale gets no second pass,
/// whatever its size. The window is placed by the first pass, never by a label. The stage-2
/// outputs (object probability, object boxes) are the whole image's. No LibTorch here.

#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "graspkit/core/grasp.h"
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
  /// The window's side over the first pass's grasp opening (the median `w` of its top
  /// `scale_grasps` grasps): 224 / 31.6 = 7.1, the training crops' side over their median opening.
  /// @pre finite, > 0.
  double window_per_opening = 7.1;
  /// How many of the first pass's top grasps measure the opening. @pre ≥ 1.
  int scale_grasps = 5;
  /// The smallest window side in input pixels (clipped to the image). @pre ≥ 32.
  int min_window = 64;
  /// Zoom only when the window reaches the canvas at least this many times the scale of the whole
  /// image (images whose grasps are already at the crops' scale get one pass). @pre ≥ 1.
  double min_gain = 1.5;
  /// @throws std::invalid_argument naming the bad field.
  void Validate() const;
};

/// The name a scored result records for the zoom: "none", or "pool" with the window rule
/// ("pool-x7.1"; "pool-x7.1-g2" when min_gain is not the default's).
std::string ZoomName(const ZoomParams& params);

/// The window's side in input pixels for the first pass's ranked grasps `first`:
/// `window_per_opening` × the median opening `w` of the top `scale_grasps` (finite, > 0) of them,
/// at least `min_window`; 0 when none of them has a usable opening.
int ZoomWindowSide(const std::vector<Grasp>& first, const ZoomParams& params);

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
