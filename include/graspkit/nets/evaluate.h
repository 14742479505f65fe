#pragma once
/// @file
/// Top-1 evaluation of a grasp detector with the rectangle metric (paper eq 12, SPEC §5) at the
/// Jaccard thresholds 0.25/0.30/0.35/0.40, and its timing. No LibTorch in this header.

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "graspkit/core/rectangle_metric.h"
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
};

struct EvaluationResult {
  RectangleMetricAccumulator overall;
  std::map<std::string, RectangleMetricAccumulator> per_group;  ///< By LabeledImage::group.
  double model_ms_per_image = 0;  ///< Mean DetectionTiming::model_ms.
  double ms_per_image = 0;        ///< Mean DetectionTiming::total_ms (BGR image → grasps).
  std::vector<ImageScore> per_image;  ///< The scored images, in input order.
};

/// Runs the detector on every image that has ground truth and scores its top-1 grasp.
/// `progress(done, total)` is called after each image when set.
EvaluationResult Evaluate(GraspDetector& detector, const std::vector<LabeledImage>& images,
                          const std::function<void(int, int)>& progress = {});

}  // namespace graspkit::nets
