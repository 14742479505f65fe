#include "graspkit/pipeline/grasp_pipeline.h"

#include <chrono>

#include "graspkit/core/error.h"
#include "graspkit/nets/letterbox.h"
#include "graspkit/nets/model_lookup.h"

namespace graspkit {

GraspPipeline::GraspPipeline(const PipelineParams& params)
    : params_(params), model_(nets::ResolveModelPath(params.model.string())) {
  params_.Validate();
  detector_ = nets::CreateGraspDetector(model_, params_.detector);
}

GraspPipeline::GraspPipeline(std::unique_ptr<nets::GraspDetector> detector, const PipelineParams& params)
    : params_(params), detector_(std::move(detector)) {
  GRASPKIT_CHECK_ARG(detector_ != nullptr, "the pipeline needs a detector");
  params_.Validate();
}

PipelineResult GraspPipeline::Run(const PipelineInput& in) {
  const auto start = std::chrono::steady_clock::now();
  CheckPipelineInput(in);
  PipelineResult r;
  cv::Mat image = in.bgr;
  if (!in.background.empty()) {
    // Background suppression (SPEC §3): what matches the empty scene becomes the letterbox's fill,
    // the colour the network saw around every training image.
    r.foreground_mask = vision::BackgroundDifferenceMask(in.bgr, in.background, params_.background);
    r.foreground_fraction = static_cast<double>(cv::countNonZero(r.foreground_mask)) / in.bgr.total();
    image = vision::ApplyForegroundMask(in.bgr, r.foreground_mask, nets::FillColour(detector_->config()));
  }
  nets::DetectionOutput detection = detector_->DetectAll(image, &r.detection);
  const auto t0 = std::chrono::steady_clock::now();
  detection.object_boxes = SuppressOverlappingBoxes(std::move(detection.object_boxes), params_.object_box_nms_iou);
  if (params_.variant != GraspVariant::kStage1) {
    if (!in.object_labels.empty()) {
      r.object_labels = in.object_labels;
      r.object_source = "given";
    } else if (params_.objects == ObjectSource::kDepth) {
      r.object_labels = ObjectLabelsFromDepth(in, detection.object_boxes, params_);
      if (!r.object_labels.empty()) r.object_source = "depth";
    }
    // The branch's instances: without given labels, or when the depth found nothing on the table.
    if (r.object_labels.empty() && detector_->HasSegmentation() && !detection.object_probability.empty()) {
      PipelineParams p = params_;
      if (!p.mask_threshold) p.mask_threshold = detector_->config().segmentation_threshold;
      // No instance passes: empty, the whole image is one object, as without the branch.
      r.object_labels = ObjectLabelsFromDetection(detection, p);
      if (!r.object_labels.empty()) r.object_source = "mask";
    }
  }
  const double tolerance_deg = 180.0 / detector_->config().angle_bins;
  r.objects = SelectObjectGrasps(detection, r.object_labels, params_, tolerance_deg);
  for (ObjectGrasp& o : r.objects) {
    if (!o.grasp) continue;
    ObjectGrasp planned = PlanImageGrasp(*o.grasp, in, params_, o.label);
    o.status = planned.status;
    o.reason = std::move(planned.reason);
    o.pose = std::move(planned.pose);
    o.plan = std::move(planned.plan);
  }
  r.ranked = std::move(detection.grasps);
  r.object_boxes = std::move(detection.object_boxes);
  const auto end = std::chrono::steady_clock::now();
  r.plan_ms = std::chrono::duration<double, std::milli>(end - t0).count();
  r.total_ms = std::chrono::duration<double, std::milli>(end - start).count();
  return r;
}

}  // namespace graspkit
