#include "graspkit/core/top_k.h"

#include <algorithm>
#include <cmath>

#include "graspkit/core/angles.h"
#include "graspkit/core/error.h"
#include "graspkit/core/rectangle_metric.h"
#include "graspkit/core/rotated_iou.h"

namespace graspkit {

void DuplicateParams::Validate() const {
  GRASPKIT_CHECK_ARG(max_iou > 0.0 && max_iou <= 1.0, "duplicate IoU must be in (0, 1], got ", max_iou);
  GRASPKIT_CHECK_ARG(centre_fraction > 0.0 && std::isfinite(centre_fraction),
                     "duplicate centre fraction must be > 0, got ", centre_fraction);
  GRASPKIT_CHECK_ARG(max_angle_deg > 0.0 && max_angle_deg <= 90.0,
                     "duplicate angle must be in (0, 90] degrees, got ", max_angle_deg);
}

bool IsNearDuplicate(const Grasp& candidate, const Grasp& higher, const DuplicateParams& params) {
  params.Validate();
  if (!candidate.IsFinite() || !higher.IsFinite()) return false;
  if (RotatedIoU(candidate, higher) > params.max_iou) return true;
  const double d = std::hypot(candidate.x - higher.x, candidate.y - higher.y);
  return d < params.centre_fraction * higher.w &&
         GraspAngleDistance(candidate.theta, higher.theta) <= DegToRad(params.max_angle_deg);
}

std::vector<int> DistinctRanking(const std::vector<Grasp>& ranked, int max_count,
                                 const DuplicateParams& params) {
  params.Validate();
  GRASPKIT_CHECK_ARG(max_count >= 0, "max_count must be >= 0, got ", max_count);
  std::vector<int> kept;
  for (int i = 0; i < static_cast<int>(ranked.size()) && static_cast<int>(kept.size()) < max_count; ++i) {
    const bool repeats = std::any_of(kept.begin(), kept.end(),
                                     [&](int j) { return IsNearDuplicate(ranked[i], ranked[j], params); });
    if (!repeats) kept.push_back(i);
  }
  return kept;
}

std::array<double, kReportedTopK.size()> TopKIoU(const std::vector<Grasp>& ranked,
                                                 const std::vector<Grasp>& ground_truth,
                                                 const DuplicateParams& params) {
  const std::vector<int> distinct = DistinctRanking(ranked, kReportedTopK.back(), params);
  std::vector<double> iou;  // of each distinct candidate, in rank order
  for (int i : distinct) iou.push_back(BestMatchingIoU(ranked[i], ground_truth));
  std::array<double, kReportedTopK.size()> out{};
  for (size_t t = 0; t < out.size(); ++t) {
    const size_t k = std::min(iou.size(), static_cast<size_t>(kReportedTopK[t]));
    for (size_t r = 0; r < k; ++r) out[t] = std::max(out[t], iou[r]);
  }
  return out;
}

}  // namespace graspkit
