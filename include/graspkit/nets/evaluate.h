#pragma once
/// @file
/// Top-1 evaluation of a grasp detector with the rectangle metric (paper eq 12, SPEC §5) at the
/// Jaccard thresholds 0.25/0.30/0.35/0.40, the angle error of the scored grasp, and its timing;
/// top-k accuracy (core/top_k.h) and each image's miss class (core/miss_class.h) beside it.
/// Which grasp of a detection is scored is the caller's choice (GraspChooser: stage 1's top-1 by
/// default, the pipeline's variants from graspkit/pipeline). No LibTorch in this header.

#include <array>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "graspkit/core/miss_class.h"
#include "graspkit/core/rectangle_metric.h"
#include "graspkit/core/top_k.h"
#include "graspkit/nets/grasp_detector.h"
#include "graspkit/nets/labeled_image.h"

namespace graspkit::nets {

/// One scored image: its top-1 grasp's BestMatchingIoU (0 when there was none), so it is
/// correct at Jaccard threshold J when `iou > J`.
struct ImageScore {
  std::string group;  ///< LabeledImage::group.
  std::string name;   ///< LabeledImage::name.
  int id = -1;        ///< LabeledImage::id.
  double iou = 0;
  /// AngleErrorToNearestDeg of the scored grasp; NaN when there was none.
  double angle_error_deg = std::numeric_limits<double>::quiet_NaN();
  /// IoU of the segmentation branch's object mask with the image's object labels (both as
  /// object vs background); NaN without a branch or labels.
  double mask_iou = std::numeric_limits<double>::quiet_NaN();
  /// The scored grasp; none when there was none (MissClass::kNoGrasp).
  std::optional<Grasp> top1;
  /// The ground-truth rectangle `miss` refers to (MissAnalysis::reference: for a hit the
  /// best-matching one); none when the image has no finite rectangle.
  std::optional<Grasp> reference;
  /// ClassifyMiss of the scored grasp at J > 0.25 (kHit when it is correct there).
  MissClass miss = MissClass::kNoGrasp;
  /// TopKIoU of the candidates (the scored grasp, then the detector's ranked grasps) for each k of
  /// kReportedTopK; the first is `iou`.
  std::array<double, kReportedTopK.size()> top_k_iou{};
};

/// The segmentation branch against the object labels, over the images that have both.
struct MaskIouSummary {
  int images = 0;
  double mean = 0;  ///< Mean per-image IoU; 0 without images.
};

/// The R-CenterNet boxes against the object labels' boxes (vision::ObjectBoxes: the minimum-area
/// rectangle of each instance, what the head is trained on), over the images that have labels, for
/// a detector with the head. A labelled box is found when a predicted box overlaps it at rotated
/// IoU above 0.5; a predicted box is right when it overlaps a labelled one so.
struct ObjectBoxSummary {
  int images = 0;
  int objects = 0;    ///< Labelled boxes (finite ones).
  int found = 0;      ///< Of `objects`, those a predicted box overlaps at IoU > 0.5.
  int predicted = 0;  ///< Predicted boxes.
  int right = 0;      ///< Of `predicted`, those that overlap a labelled box at IoU > 0.5.
  double mean_best_iou = 0;  ///< Mean over `objects` of the best predicted box's IoU (0 when none).
  /// Median |Δθ| modulo 180° of the found boxes and their best predicted ones, degrees; 0 without.
  double median_angle_error_deg = 0;
};

/// The absolute angle error of the scored grasps, degrees.
struct AngleErrorSummary {
  int images = 0;        ///< Images with a scored grasp (those without one are not in the sample).
  double mean_deg = 0;   ///< 0 without images.
  double p95_deg = 0;    ///< Percentile 0.95 (core/stats.h); 0 without images.
};

struct EvaluationResult {
  RectangleMetricAccumulator overall;
  std::map<std::string, RectangleMetricAccumulator> per_group;  ///< By LabeledImage::group.
  double model_ms_per_image = 0;  ///< Mean DetectionTiming::model_ms.
  double ms_per_image = 0;        ///< Mean DetectionTiming::total_ms (BGR image → grasps).
  std::vector<ImageScore> per_image;  ///< The scored images, in input order.
  AngleErrorSummary angle_error;      ///< Over the images whose scored grasp exists.
  MaskIouSummary mask_iou;            ///< Over the images with labels, for a detector with the branch.
  ObjectBoxSummary object_boxes;      ///< Over the images with labels, for a detector with the head.
  /// Top-k accuracy for each k of kReportedTopK (ImageScore::top_k_iou); top_k[0] equals `overall`.
  std::array<RectangleMetricAccumulator, kReportedTopK.size()> top_k;
};

/// Picks the grasp to score from one image's detection (`bgr` is the image it ran on); nothing:
/// the image counts as predicted wrong (RectangleMetricAccumulator::unpredicted).
using GraspChooser = std::function<std::optional<Grasp>(const DetectionOutput& detection, const cv::Mat& bgr)>;

/// |θ − θ_gt| modulo 180°, degrees in [0°, 90°], against the finite ground-truth rectangle whose
/// centre is nearest `prediction`'s (the first of equals); NaN when there is none or the
/// prediction is not finite.
double AngleErrorToNearestDeg(const Grasp& prediction, const std::vector<Grasp>& ground_truth);

/// Runs the detector on every image that has ground truth and scores one grasp of it: the top-1
/// of the ranked grasps, or with `choose` the grasp it picks from the detector's DetectAll
/// output. Top-k ranks the scored grasp first, then the detector's ranked grasps, near-duplicates
/// counted once (core/top_k.h); the miss class is the scored grasp's. `progress(done, total)` is
/// called after each image when set.
EvaluationResult Evaluate(GraspDetector& detector, const std::vector<LabeledImage>& images,
                          const std::function<void(int, int)>& progress = {}, const GraspChooser& choose = {});

}  // namespace graspkit::nets
