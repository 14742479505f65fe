#include "graspkit/core/rectangle_metric.h"

#include <cmath>
#include <cstdio>

#include "graspkit/core/angles.h"
#include "graspkit/core/error.h"
#include "graspkit/core/rotated_iou.h"

namespace graspkit {

std::string JaccardThresholdLabel(double jaccard_threshold) {
  char label[32];
  std::snprintf(label, sizeof label, "%.2f", jaccard_threshold);
  return label;
}

double BestMatchingIoU(const Grasp& prediction, const std::vector<Grasp>& ground_truth,
                       double max_angle_deg) {
  if (!prediction.IsFinite()) return 0.0;
  const double max_angle = DegToRad(max_angle_deg);
  double best = 0.0;
  for (const Grasp& gt : ground_truth) {
    if (GraspAngleDistance(prediction.theta, gt.theta) >= max_angle) continue;
    best = std::max(best, RotatedIoU(prediction, gt));
  }
  return best;
}

bool IsCorrectGrasp(const Grasp& prediction, const std::vector<Grasp>& ground_truth,
                    const RectangleMetricParams& params) {
  GRASPKIT_CHECK_ARG(params.jaccard_threshold >= 0.0 && params.jaccard_threshold < 1.0,
                     "Jaccard threshold must be in [0, 1), got ", params.jaccard_threshold);
  GRASPKIT_CHECK_ARG(params.max_angle_deg > 0.0 && params.max_angle_deg <= 90.0,
                     "angle limit must be in (0, 90] degrees, got ", params.max_angle_deg);
  return BestMatchingIoU(prediction, ground_truth, params.max_angle_deg) > params.jaccard_threshold;
}

Top1Score ScoreTop1(const std::vector<Grasp>* ranked, const std::vector<Grasp>& ground_truth) {
  Top1Score s;
  s.scored = !ground_truth.empty();
  s.predicted = ranked != nullptr && !ranked->empty();
  if (s.scored && s.predicted) s.iou = BestMatchingIoU(ranked->front(), ground_truth);
  return s;
}

double RectangleMetricAccumulator::Add(const Top1Score& score) {
  if (!score.scored) {
    ++no_ground_truth_;
    return score.iou;
  }
  ++images_;
  if (!score.predicted) {
    ++unpredicted_;
    return score.iou;
  }
  for (size_t i = 0; i < kReportedJaccardThresholds.size(); ++i) {
    if (IsCorrectAt(score.iou, kReportedJaccardThresholds[i])) ++correct_[i];
  }
  return score.iou;
}

Top1Score RectangleMetricAccumulator::AddTop1(const std::vector<Grasp>* ranked,
                                              const std::vector<Grasp>& ground_truth) {
  const Top1Score s = ScoreTop1(ranked, ground_truth);
  Add(s);
  return s;
}

double RectangleMetricAccumulator::Add(const Grasp* top1, const std::vector<Grasp>& ground_truth) {
  Top1Score s;
  s.scored = true;
  s.predicted = top1 != nullptr;
  if (s.predicted) s.iou = BestMatchingIoU(*top1, ground_truth);
  return Add(s);
}

double RectangleMetricAccumulator::Accuracy(double jaccard_threshold) const {
  for (size_t i = 0; i < kReportedJaccardThresholds.size(); ++i) {
    if (std::abs(kReportedJaccardThresholds[i] - jaccard_threshold) < 1e-9) {
      return images_ == 0 ? 0.0 : static_cast<double>(correct_[i]) / images_;
    }
  }
  throw std::invalid_argument(internal::Concat("Jaccard threshold ", jaccard_threshold,
                                               " is not one of 0.25, 0.30, 0.35, 0.40"));
}

std::map<std::string, double> RectangleMetricAccumulator::AccuracyTable() const {
  std::map<std::string, double> table;
  for (double j : kReportedJaccardThresholds) table[JaccardThresholdLabel(j)] = Accuracy(j);
  return table;
}

}  // namespace graspkit
