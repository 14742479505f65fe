#include "graspkit/pipeline/grasp_pipeline.h"

#include <chrono>
#include <set>

#include "graspkit/core/error.h"
#include "graspkit/nets/model_lookup.h"
#include "pipeline/internal.h"

namespace graspkit {

using internal::CheckPipelineInput;
using internal::LabelAt;

GraspPipeline::GraspPipeline(const PipelineParams& params)
    : params_(params), model_(nets::ResolveModelPath(params.model.string())) {
  params_.plan.Validate();
  detector_ = nets::CreateGraspDetector(model_, params_.detector);
}

GraspPipeline::GraspPipeline(std::unique_ptr<nets::GraspDetector> detector, const PipelineParams& params)
    : params_(params), detector_(std::move(detector)) {
  GRASPKIT_CHECK_ARG(detector_ != nullptr, "the pipeline needs a detector");
  params_.plan.Validate();
}

PipelineResult GraspPipeline::Run(const PipelineInput& in) {
  CheckPipelineInput(in);
  PipelineResult r;
  r.ranked = detector_->DetectTimed(in.bgr, &r.detection);
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<int> labels;
  if (in.object_labels.empty()) {
    labels.push_back(0);
  } else {
    std::set<int> seen;
    for (int row = 0; row < in.object_labels.rows; ++row) {
      for (int col = 0; col < in.object_labels.cols; ++col) {
        const int l = LabelAt(in.object_labels, row, col);
        if (l != 0) seen.insert(l);
      }
    }
    labels.assign(seen.begin(), seen.end());
  }
  for (const int label : labels) {
    const std::optional<Grasp> g = in.object_labels.empty()
                                       ? (r.ranked.empty() ? std::nullopt : std::optional<Grasp>(r.ranked.front()))
                                       : BestGraspOnLabel(r.ranked, in.object_labels, label);
    if (!g) {
      ObjectGrasp none;
      none.label = label;
      none.status = ObjectStatus::kNoGrasp;
      none.reason = in.object_labels.empty() ? "the detector found no grasp in the image"
                                             : "the detector found no grasp centred on object " + std::to_string(label);
      r.objects.push_back(std::move(none));
      continue;
    }
    r.objects.push_back(PlanImageGrasp(*g, in, params_, label));
  }
  r.plan_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace graspkit
