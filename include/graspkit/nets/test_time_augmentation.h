#pragma once
/// @file
/// Test-time augmentation: the detector also runs on mirror images of the input, each mirror's
/// grasps are mapped back, and the candidates are pooled by agreement. A grasp that every view
/// finds keeps its score; one that a single view finds keeps 1/V of it (V views), so boxes that
/// depend on the view (the oversize boxes over small objects that dominate the misses) fall down
/// the ranking. The segmentation branch's object probability is the mean of the views'; the
/// R-CenterNet boxes are the original view's. No LibTorch here.

#include <memory>
#include <string>
#include <vector>

#include "graspkit/core/grasp.h"
#include "graspkit/nets/grasp_detector.h"

namespace graspkit::nets {

/// Which views are added to the input.
enum class TtaMode {
  kNone,   ///< The input only.
  kFlips,  ///< + the left-right, the up-down and both mirrors (4 views).
};

/// "none", "flips". @throws std::invalid_argument for another name (names it).
TtaMode ParseTtaMode(const std::string& name);
std::string ToString(TtaMode mode);

/// How the views' candidates are pooled.
struct TtaPoolParams {
  /// Two candidates are the same grasp when their rotated IoU is above this and ... @pre in [0, 1).
  double min_iou = 0.5;
  /// ... their angles are within this (one 10° bin of the detector either way). @pre in (0, 90].
  double max_angle_deg = 15.0;
  /// @throws std::invalid_argument naming the bad field.
  void Validate() const;
};

/// Pools the ranked grasps of V views (each already in the original image's pixels): every
/// candidate's score becomes the mean over the views of the best score of a matching grasp in
/// that view (its own view included; 0 where a view has none); its geometry the score-weighted mean
/// of those matches (the angle averaged on the doubled-angle circle). Candidates that repeat a
/// better-pooled one (core/top_k.h IsNearDuplicate) are dropped; the result is ranked best first
/// and holds at most `max_count` grasps (0: no limit).
/// @throws std::invalid_argument for bad params or no views.
std::vector<Grasp> PoolAugmentedGrasps(const std::vector<std::vector<Grasp>>& views, int max_count,
                                       const TtaPoolParams& params = {});

/// A grasp of a mirror image mapped back to the original's pixels (the mirror is its own inverse):
/// left-right (x → cols − 1 − x) and/or up-down (y → rows − 1 − y); each mirror negates θ.
Grasp MirrorGrasp(const Grasp& g, bool left_right, bool up_down, int cols, int rows);

/// `detector` with test-time augmentation; kNone gives `detector` back unchanged.
/// @throws std::invalid_argument for a null detector.
std::unique_ptr<GraspDetector> WithTestTimeAugmentation(std::unique_ptr<GraspDetector> detector, TtaMode mode,
                                                        const TtaPoolParams& params = {});

}  // namespace graspkit::nets
