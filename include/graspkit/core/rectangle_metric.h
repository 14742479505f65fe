#pragma once
/// @file
/// The rectangle metric (paper eq 12, SPEC §5): a predicted grasp is correct when some
/// ground-truth rectangle has an angle difference below 30° (modulo 180°) and a Jaccard index
/// (rotated-rectangle IoU) above J.

#include <array>
#include <map>
#include <string>
#include <vector>

#include "graspkit/core/grasp.h"

namespace graspkit {

/// Parameters of the rectangle metric.
struct RectangleMetricParams {
  double jaccard_threshold = 0.25;  ///< J; correct when IoU > J. @pre 0 ≤ J < 1.
  double max_angle_deg = 30.0;      ///< Correct when |Δθ| (mod 180°) < this. @pre > 0.
};

/// The Jaccard thresholds reported side by side: 0.25 (the paper's) and the stricter ones.
inline constexpr std::array<double, 4> kReportedJaccardThresholds{0.25, 0.30, 0.35, 0.40};

/// A threshold's label in tables and JSON: "0.25", "0.30", ...
std::string JaccardThresholdLabel(double jaccard_threshold);

/// Whether a prediction whose BestMatchingIoU is `iou` is correct at threshold J: IoU above J.
inline bool IsCorrectAt(double iou, double jaccard_threshold) { return iou > jaccard_threshold; }

/// True when `prediction` matches at least one of `ground_truth` under `params`.
/// An empty ground truth, or a non-finite prediction, is never matched.
/// @throws std::invalid_argument for thresholds outside their ranges.
bool IsCorrectGrasp(const Grasp& prediction, const std::vector<Grasp>& ground_truth,
                    const RectangleMetricParams& params = {});

/// The largest IoU of `prediction` with any ground-truth rectangle within the angle limit
/// (0 when none is within it).
double BestMatchingIoU(const Grasp& prediction, const std::vector<Grasp>& ground_truth,
                       double max_angle_deg = 30.0);

/// One image's top-1 score: the one rule of `graspkit score`, nets::Evaluate and every report
/// built on them (docs/foundation.md, "Rectangle metric").
struct Top1Score {
  /// False when the image has no ground truth (every rectangle NaN): it is not scored, only
  /// counted (RectangleMetricAccumulator::no_ground_truth).
  bool scored = false;
  /// False when no grasp was predicted (no prediction, or an empty ranked list): the image is
  /// scored wrong at every threshold and counted (RectangleMetricAccumulator::unpredicted).
  bool predicted = false;
  /// BestMatchingIoU of the top-1 grasp; 0 when not predicted or not scored. Correct at J when
  /// `iou > J` (IsCorrectAt).
  double iou = 0.0;
};

/// Scores one image's ranked predictions (best first) against its ground truth: the top-1
/// grasp's BestMatchingIoU. `ranked` is nullptr when the image has no prediction at all.
/// Never skips an image silently: see Top1Score.
Top1Score ScoreTop1(const std::vector<Grasp>* ranked, const std::vector<Grasp>& ground_truth);

/// Accumulates top-1 accuracy at the reported thresholds.
class RectangleMetricAccumulator {
 public:
  /// Adds one image's ScoreTop1 result: an unscored image only counts in no_ground_truth(); an
  /// unpredicted one is an image scored wrong. Returns `score.iou`.
  double Add(const Top1Score& score);
  /// Adds ScoreTop1(ranked, ground_truth) and returns it.
  Top1Score AddTop1(const std::vector<Grasp>* ranked, const std::vector<Grasp>& ground_truth);
  /// Scores one image from its top-1 grasp alone (nullptr when the model gave none: counted
  /// wrong, and in unpredicted()). Unlike AddTop1, an empty ground truth is scored (wrong).
  /// Returns its BestMatchingIoU (0 for none): correct at J when it is above J.
  double Add(const Grasp* top1, const std::vector<Grasp>& ground_truth);
  /// Images scored (unpredicted ones included, no_ground_truth ones not).
  int images() const { return images_; }
  /// Scored images without a prediction (counted wrong).
  int unpredicted() const { return unpredicted_; }
  /// Images left unscored for having no ground truth.
  int no_ground_truth() const { return no_ground_truth_; }
  /// Fraction correct at threshold J (one of kReportedJaccardThresholds).
  double Accuracy(double jaccard_threshold) const;
  /// Threshold label ("0.25") → accuracy, for JSON.
  std::map<std::string, double> AccuracyTable() const;

 private:
  int images_ = 0, unpredicted_ = 0, no_ground_truth_ = 0;
  std::array<int, kReportedJaccardThresholds.size()> correct_{};
};

}  // namespace graspkit
