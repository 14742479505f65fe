#include "graspkit/core/miss_class.h"

#include <cmath>
#include <stdexcept>

#include "graspkit/core/angles.h"
#include "graspkit/core/error.h"
#include "graspkit/core/rectangle_metric.h"
#include "graspkit/core/rotated_iou.h"

namespace graspkit {

std::string ToString(MissClass miss) {
  switch (miss) {
    case MissClass::kHit:
      return "hit";
    case MissClass::kNoGrasp:
      return "no_grasp";
    case MissClass::kWrongPlace:
      return "wrong_place";
    case MissClass::kAngleBin:
      return "angle_bin";
    case MissClass::kTooBigW:
      return "too_big_w";
    case MissClass::kTooSmallW:
      return "too_small_w";
    case MissClass::kTooBigH:
      return "too_big_h";
    case MissClass::kTooSmallH:
      return "too_small_h";
    case MissClass::kOther:
      return "other";
  }
  return "other";
}

MissClass ParseMissClass(const std::string& text) {
  for (MissClass c : kMissClasses) {
    if (ToString(c) == text) return c;
  }
  throw std::invalid_argument(
      "unknown miss class \"" + text +
      "\" (expected hit, no_grasp, wrong_place, angle_bin, too_big_w, too_small_w, too_big_h, "
      "too_small_h or other)");
}

void MissParams::Validate() const {
  GRASPKIT_CHECK_ARG(jaccard_threshold >= 0.0 && jaccard_threshold < 1.0,
                     "Jaccard threshold must be in [0, 1), got ", jaccard_threshold);
  GRASPKIT_CHECK_ARG(max_angle_deg > 0.0 && max_angle_deg <= 90.0,
                     "angle limit must be in (0, 90] degrees, got ", max_angle_deg);
  GRASPKIT_CHECK_ARG(place_fraction > 0.0 && std::isfinite(place_fraction),
                     "place fraction must be > 0, got ", place_fraction);
}

namespace {

// Fills the measurements of `a` against ground_truth[a.reference].
void Measure(const Grasp& top1, const std::vector<Grasp>& ground_truth, MissAnalysis& a) {
  if (a.reference < 0) return;
  const Grasp& g = ground_truth[a.reference];
  a.centre_distance_px = std::hypot(top1.x - g.x, top1.y - g.y);
  a.angle_error_deg = RadToDeg(GraspAngleDistance(top1.theta, g.theta));
  a.w_ratio = top1.w / g.w;
  a.h_ratio = top1.h / g.h;
}

}  // namespace

MissAnalysis ClassifyMiss(const Grasp* top1, const std::vector<Grasp>& ground_truth,
                          const MissParams& params) {
  params.Validate();
  MissAnalysis a;
  const int n = static_cast<int>(ground_truth.size());
  if (top1 == nullptr || !top1->IsFinite()) {
    for (int i = 0; i < n && a.reference < 0; ++i) {
      if (ground_truth[i].IsFinite()) a.reference = i;
    }
    a.miss = MissClass::kNoGrasp;
    return a;
  }
  const Grasp& p = *top1;
  const double max_angle = DegToRad(params.max_angle_deg);
  const auto within_angle = [&](const Grasp& g) { return GraspAngleDistance(p.theta, g.theta) < max_angle; };
  // The best-matching rectangle (BestMatchingIoU's), and the close ones.
  std::vector<int> close;
  int nearest = -1;
  double nearest_d = 0;
  for (int i = 0; i < n; ++i) {
    const Grasp& g = ground_truth[i];
    if (!g.IsFinite()) continue;
    const double d = std::hypot(p.x - g.x, p.y - g.y);
    if (nearest < 0 || d < nearest_d) {
      nearest = i;
      nearest_d = d;
    }
    if (d <= params.place_fraction * g.w) close.push_back(i);
    if (within_angle(g)) {
      const double iou = RotatedIoU(p, g);
      if (iou > a.iou) {
        a.iou = iou;
        a.reference = i;
      }
    }
  }
  if (IsCorrectAt(a.iou, params.jaccard_threshold)) {
    a.miss = MissClass::kHit;
    Measure(p, ground_truth, a);
    return a;
  }
  if (close.empty()) {
    a.miss = MissClass::kWrongPlace;
    a.reference = nearest;
    Measure(p, ground_truth, a);
    return a;
  }
  // The top-1 corrected towards each close rectangle: the first correction (angle, then size)
  // that makes it match names the class; the rectangle it matches best is the reference.
  int best = -1;
  double best_iou = 0;
  for (int i : close) {
    Grasp turned = p;
    turned.theta = ground_truth[i].theta;
    const double iou = RotatedIoU(turned, ground_truth[i]);
    if (IsCorrectAt(iou, params.jaccard_threshold) && iou > best_iou) {
      best = i;
      best_iou = iou;
    }
  }
  if (best >= 0) {
    a.miss = MissClass::kAngleBin;
    a.reference = best;
    Measure(p, ground_truth, a);
    return a;
  }
  for (int i : close) {
    const Grasp& g = ground_truth[i];
    if (!within_angle(g)) continue;
    Grasp resized = p;
    resized.w = g.w;
    resized.h = g.h;
    const double iou = RotatedIoU(resized, g);
    if (IsCorrectAt(iou, params.jaccard_threshold) && iou > best_iou) {
      best = i;
      best_iou = iou;
    }
  }
  if (best >= 0) {
    a.reference = best;
    Measure(p, ground_truth, a);
    const double lw = std::abs(std::log(a.w_ratio)), lh = std::abs(std::log(a.h_ratio));
    if (lw >= lh) {
      a.miss = a.w_ratio > 1 ? MissClass::kTooBigW : MissClass::kTooSmallW;
    } else {
      a.miss = a.h_ratio > 1 ? MissClass::kTooBigH : MissClass::kTooSmallH;
    }
    return a;
  }
  a.miss = MissClass::kOther;
  // The close rectangle with the largest IoU within the angle limit, else the nearest close one.
  int r = -1;
  double r_iou = 0, r_d = 0;
  for (int i : close) {
    const Grasp& g = ground_truth[i];
    const double iou = within_angle(g) ? RotatedIoU(p, g) : 0.0;
    const double d = std::hypot(p.x - g.x, p.y - g.y);
    if (r < 0 || iou > r_iou || (iou == r_iou && d < r_d)) {
      r = i;
      r_iou = iou;
      r_d = d;
    }
  }
  a.reference = r;
  Measure(p, ground_truth, a);
  return a;
}

}  // namespace graspkit
