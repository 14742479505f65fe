#include "graspkit/nets/evaluate.h"

#include <cmath>

#include <opencv2/core.hpp>

#include "graspkit/core/angles.h"
#include "graspkit/core/rotated_iou.h"
#include "graspkit/core/stats.h"
#include "graspkit/nets/cornell_images.h"
#include "graspkit/vision/object_masks.h"

namespace graspkit::nets {

double AngleErrorToNearestDeg(const Grasp& prediction, const std::vector<Grasp>& ground_truth) {
  if (!prediction.IsFinite()) return std::numeric_limits<double>::quiet_NaN();
  const Grasp* nearest = nullptr;
  double best = 0;
  for (const Grasp& g : ground_truth) {
    if (!g.IsFinite()) continue;
    const double d = std::hypot(g.x - prediction.x, g.y - prediction.y);
    if (!nearest || d < best) {
      nearest = &g;
      best = d;
    }
  }
  if (!nearest) return std::numeric_limits<double>::quiet_NaN();
  return RadToDeg(GraspAngleDistance(prediction.theta, nearest->theta));
}

namespace {

Grasp AsGrasp(const RotatedBox& b) {
  Grasp g;
  g.x = b.x;
  g.y = b.y;
  g.w = b.w;
  g.h = b.h;
  g.theta = b.theta;
  return g;
}

// One image's predicted object boxes against its labels' boxes, added to `sum`; `best_ious` and
// `angle_errors` collect the labelled boxes' best IoU and the found ones' angle error.
void AddObjectBoxes(const std::vector<RotatedBox>& predicted, const cv::Mat& labels, ObjectBoxSummary& sum,
                    std::vector<double>& best_ious, std::vector<double>& angle_errors) {
  std::vector<Grasp> truth, pred;
  for (const RotatedBox& b : vision::ObjectBoxesOfLabels(labels)) {
    if (b.IsFinite()) truth.push_back(AsGrasp(b));
  }
  for (const RotatedBox& b : predicted) {
    if (b.IsFinite()) pred.push_back(AsGrasp(b));
  }
  ++sum.images;
  sum.objects += static_cast<int>(truth.size());
  sum.predicted += static_cast<int>(pred.size());
  std::vector<bool> right(pred.size(), false);
  for (const Grasp& t : truth) {
    double best = 0;
    const Grasp* match = nullptr;
    for (size_t i = 0; i < pred.size(); ++i) {
      const double iou = RotatedIoU(t, pred[i]);
      if (iou > 0.5) right[i] = true;
      if (iou > best) {
        best = iou;
        match = &pred[i];
      }
    }
    best_ious.push_back(best);
    if (best > 0.5) {
      ++sum.found;
      angle_errors.push_back(RadToDeg(GraspAngleDistance(t.theta, match->theta)));
    }
  }
  for (bool r : right) sum.right += r ? 1 : 0;
}

}  // namespace

EvaluationResult Evaluate(GraspDetector& detector, const std::vector<LabeledImage>& images,
                          const std::function<void(int, int)>& progress, const GraspChooser& choose) {
  EvaluationResult r;
  double model_ms = 0, total_ms = 0;
  int timed = 0;
  std::vector<double> angle_errors, mask_ious, box_ious, box_angle_errors;
  const bool boxes = detector.HasObjectBoxes();
  const int total = static_cast<int>(images.size());
  for (int i = 0; i < total; ++i) {
    const LabeledImage& image = images[i];
    if (image.grasps.empty()) {
      // Not scored (no ground truth), counted: no need to run the detector for it.
      r.overall.AddTop1(nullptr, image.grasps);  // counted in overall.no_ground_truth()
      for (RectangleMetricAccumulator& at_k : r.top_k) at_k.AddTop1(nullptr, image.grasps);
    } else {
      DetectionTiming timing;
      // One image's pixels at a time: streamed images are decoded here and freed after it.
      const cv::Mat bgr = PixelsOf(image);
      std::vector<Grasp> scored;  // the scored grasp first (ScoreTop1's rule); empty: none
      DetectionOutput detection = detector.DetectAll(bgr, &timing);
      // Top-k's candidates: the scored grasp, then the ranked ones (its copy among them counted once).
      std::vector<Grasp> candidates;
      if (choose) {
        const std::optional<Grasp> chosen = choose(detection, bgr);
        if (chosen) scored.push_back(*chosen);
        candidates = scored;
        candidates.insert(candidates.end(), detection.grasps.begin(), detection.grasps.end());
      } else {
        scored = std::move(detection.grasps);
      }
      const std::vector<Grasp>& ranked = choose ? candidates : scored;
      const Top1Score score = r.overall.AddTop1(&scored, image.grasps);
      r.per_group[image.group].Add(score);
      ImageScore s{image.group, image.name, image.id, score.iou};
      if (!scored.empty()) s.angle_error_deg = AngleErrorToNearestDeg(scored.front(), image.grasps);
      if (!scored.empty()) s.top1 = scored.front();
      const MissAnalysis miss = ClassifyMiss(scored.empty() ? nullptr : &scored.front(), image.grasps);
      s.miss = miss.miss;
      if (miss.reference >= 0) s.reference = image.grasps[miss.reference];
      // With a chooser and no chosen grasp the image is unpredicted: top-k ranks nothing either.
      if (!scored.empty()) s.top_k_iou = TopKIoU(ranked, image.grasps);
      for (size_t k = 0; k < s.top_k_iou.size(); ++k) {
        Top1Score at_k = score;
        at_k.iou = s.top_k_iou[k];
        r.top_k[k].Add(at_k);
      }
      if (std::isfinite(s.angle_error_deg)) angle_errors.push_back(s.angle_error_deg);
      if (!detection.object_probability.empty() && !image.object_labels.empty() &&
          detection.object_probability.size() == image.object_labels.size()) {
        cv::Mat predicted, truth, both, either;
        cv::compare(detection.object_probability, detector.config().segmentation_threshold, predicted, cv::CMP_GT);
        cv::compare(image.object_labels, 0, truth, cv::CMP_GT);
        cv::bitwise_and(predicted, truth, both);
        cv::bitwise_or(predicted, truth, either);
        const int u = cv::countNonZero(either);
        s.mask_iou = u == 0 ? 1.0 : static_cast<double>(cv::countNonZero(both)) / u;
        mask_ious.push_back(s.mask_iou);
      }
      if (boxes && !image.object_labels.empty() && image.object_labels.type() == CV_32SC1 &&
          image.object_labels.size() == bgr.size()) {
        AddObjectBoxes(detection.object_boxes, image.object_labels, r.object_boxes, box_ious, box_angle_errors);
      }
      r.per_image.push_back(s);
      model_ms += timing.model_ms;
      total_ms += timing.total_ms;
      ++timed;
    }
    if (progress) progress(i + 1, total);
  }
  if (timed > 0) {
    r.model_ms_per_image = model_ms / timed;
    r.ms_per_image = total_ms / timed;
  }
  r.angle_error.images = static_cast<int>(angle_errors.size());
  r.angle_error.mean_deg = Mean(angle_errors);
  r.angle_error.p95_deg = Percentile(angle_errors, 0.95);
  r.mask_iou.images = static_cast<int>(mask_ious.size());
  r.mask_iou.mean = Mean(mask_ious);
  r.object_boxes.mean_best_iou = Mean(box_ious);
  r.object_boxes.median_angle_error_deg = box_angle_errors.empty() ? 0.0 : Percentile(box_angle_errors, 0.5);
  return r;
}

}  // namespace graspkit::nets
