#pragma once
/// @file
/// Top-k accuracy of a ranked grasp list under the rectangle metric (rectangle_metric.h): whether
/// a correct grasp is among the first k distinct candidates, near-duplicates of a higher-ranked
/// candidate counted once (docs/detector.md, "What the misses are made of").

#include <array>
#include <vector>

#include "graspkit/core/grasp.h"

namespace graspkit {

/// The k reported side by side: 1 (the metric's top-1), 3 and 5.
inline constexpr std::array<int, 3> kReportedTopK{1, 3, 5};

/// When a lower-ranked candidate repeats a higher-ranked one.
struct DuplicateParams {
  /// A duplicate when the two rectangles' rotated IoU is above this. @pre in (0, 1].
  double max_iou = 0.5;
  /// ... or when the centres are closer than this fraction of the higher-ranked one's w
  /// @pre > 0
  double centre_fraction = 0.25;
  /// ... and the angles within this (two of the detector's 10° bins). @pre in (0, 90].
  double max_angle_deg = 20.0;
  /// @throws std::invalid_argument naming the bad field.
  void Validate() const;
};

/// Whether `candidate` repeats `higher` (a higher-ranked candidate) under `params`. A non-finite
/// grasp repeats nothing.
/// @throws std::invalid_argument for bad params.
bool IsNearDuplicate(const Grasp& candidate, const Grasp& higher, const DuplicateParams& params = {});

/// Indices into `ranked` (best first) of its first `max_count` distinct candidates: each kept one
/// repeats no kept one above it (IsNearDuplicate). The first is always kept, so a top-1 stays the
/// top-1; a non-finite grasp repeats nothing (and matches no ground truth).
/// @throws std::invalid_argument for bad params or a negative max_count.
std::vector<int> DistinctRanking(const std::vector<Grasp>& ranked, int max_count,
                                 const DuplicateParams& params = {});

/// For each k of kReportedTopK, the largest BestMatchingIoU (30° limit) of the first k distinct
/// candidates of `ranked` with `ground_truth`: 0 when there is none, so the image is correct at
/// top-k and threshold J when the k-th value is above J. The first value is the top-1's.
/// @throws std::invalid_argument for bad params.
std::array<double, kReportedTopK.size()> TopKIoU(const std::vector<Grasp>& ranked,
                                                 const std::vector<Grasp>& ground_truth,
                                                 const DuplicateParams& params = {});

}  // namespace graspkit
