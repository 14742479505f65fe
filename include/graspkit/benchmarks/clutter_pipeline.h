#pragma once
/// @file
/// The detector's clutter planner: the rendered frame through the whole pipeline
/// (graspkit/pipeline/grasp_pipeline.h: stage 1, masks, stage 2, base-frame poses, IK), its
/// planned objects ranked by their grasp's score. Part of graspkit::benchmarks with the nets
/// layer.

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "graspkit/pipeline/grasp_pipeline.h"
#include "graspkit/benchmarks/clutter.h"

namespace graspkit::sim {

/// Pipeline settings that fit a scene: the planner's table height, fingertip reach and approach
/// as RunGraspTrial plans them, with `base`'s model, detector options, variant and mask settings.
PipelineParams PipelineParamsForScene(const Scene& scene, const GraspTrialParams& trial, PipelineParams base = {});

/// The pipeline's input for a rendered frame of `scene`: colour, depth, intrinsics, X_BC, the
/// scene's arm (tool included) at its current joints; with `rendered_labels`, the renderer's
/// segmentation as the objects (instead of the predicted mask's instances).
PipelineInput PipelineInputOf(const Scene& scene, const RenderedFrame& frame, bool rendered_labels = false);

/// The proposal from a pipeline result: the objects with status ok, by their grasp's score,
/// best first, each with the scene object under its grasp centre.
ClutterProposal ProposalFromPipeline(const PipelineResult& result, const RenderedFrame& frame);

/// A planner running `pipeline` (kept by reference: it must outlive the planner) on each frame;
/// when `last` is given, each run's whole result is stored there (for a report or a picture).
ClutterPlanner MakePipelineClutterPlanner(GraspPipeline& pipeline, bool rendered_labels = false,
                                          std::shared_ptr<PipelineResult> last = nullptr);

/// The planners of ParseClutterVariants' names: the oracle, and a pipeline per detector variant
/// (`base` with that variant, fitted to the cell by PipelineParamsForScene), which it owns.
struct ClutterPlanners {
  std::map<std::string, ClutterPlanner> planners;
  std::vector<std::unique_ptr<GraspPipeline>> pipelines;
};

/// @throws std::invalid_argument for an unknown variant; DataError for a model that does not load.
ClutterPlanners MakeClutterPlanners(const std::vector<std::string>& variants, const ClutterParams& params,
                                    PipelineParams base, bool rendered_labels);

}  // namespace graspkit::sim
