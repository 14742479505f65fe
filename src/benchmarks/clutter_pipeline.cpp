#include "graspkit/benchmarks/clutter_pipeline.h"

#include <algorithm>
#include <cmath>

#include "graspkit/sim_bridge/frame_image.h"

namespace graspkit::sim {

PipelineParams PipelineParamsForScene(const Scene& scene, const GraspTrialParams& trial, PipelineParams base) {
  base.plan.approach_height_m = trial.approach_height_m;
  base.plan.grasp_depth_m = trial.grasp_depth_m;
  base.plan.table_z_m = scene.platform_top_z();
  base.plan.fingertip_clearance_m = trial.fingertip_clearance_m;
  base.plan.tcp_to_fingertip_m = scene.tcp_to_fingertip_m();
  base.plan.motion = trial.motion;
  return base;
}

PipelineInput PipelineInputOf(const Scene& scene, const RenderedFrame& frame, bool rendered_labels) {
  PipelineInput in;
  in.bgr = BgrImageOf(frame);
  in.depth = DepthImageOf(frame);
  in.camera = scene.camera();
  in.X_BC = scene.X_BC();
  in.robot = scene.robot();
  in.q_current = scene.ArmPositions();
  if (rendered_labels) {
    cv::Mat labels = LabelImageOf(frame);
    labels.setTo(0, labels == 255);  // the robot is no object
    in.object_labels = labels;
  }
  return in;
}

ClutterProposal ProposalFromPipeline(const PipelineResult& result, const RenderedFrame& frame) {
  ClutterProposal p;
  p.planning_ms = result.total_ms;
  std::string failure;
  for (const ObjectGrasp& o : result.objects) {
    if (!o) {
      if (failure.empty()) failure = std::string(ToString(o.status)) + (o.reason.empty() ? "" : ": " + o.reason);
      continue;
    }
    ClutterCandidate c;
    c.grasp = *o.grasp;
    c.pose = *o.pose;
    c.object = frame.ObjectAt(c.grasp.x, c.grasp.y);
    p.ranked.push_back(c);
  }
  std::stable_sort(p.ranked.begin(), p.ranked.end(),
                   [](const ClutterCandidate& a, const ClutterCandidate& b) { return a.grasp.score > b.grasp.score; });
  if (p.ranked.empty()) p.failure = result.objects.empty() ? "the pipeline found no object" : failure;
  return p;
}

ClutterPlanner MakePipelineClutterPlanner(GraspPipeline& pipeline, bool rendered_labels,
                                          std::shared_ptr<PipelineResult> last) {
  return [&pipeline, rendered_labels, last](const Scene& scene, const RenderedFrame& frame) {
    PipelineResult r = pipeline.Run(PipelineInputOf(scene, frame, rendered_labels));
    ClutterProposal p = ProposalFromPipeline(r, frame);
    if (last) *last = std::move(r);
    return p;
  };
}

ClutterPlanners MakeClutterPlanners(const std::vector<std::string>& variants, const ClutterParams& params,
                                    PipelineParams base, bool rendered_labels) {
  ClutterPlanners out;
  const Scene probe(params.scene);  // the cell's table height and fingertip reach
  for (const std::string& v : variants) {
    if (v == "oracle") {
      out.planners[v] = MakeOracleClutterPlanner(params.jaw_check);
      continue;
    }
    base.variant = ParseGraspVariant(v);
    out.pipelines.push_back(std::make_unique<GraspPipeline>(PipelineParamsForScene(probe, params.trial, base)));
    out.planners[v] = MakePipelineClutterPlanner(*out.pipelines.back(), rendered_labels);
  }
  return out;
}

}  // namespace graspkit::sim
