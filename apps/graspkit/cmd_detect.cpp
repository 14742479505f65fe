// graspkit detect: the pipeline (graspkit/pipeline) on one image — a grasp per object, the ranked
// grasps, printed and optionally drawn; with depth, intrinsics and hand-eye each object's
// base-frame pose; with a robot too, the joints that reach it. The lab adds the tuning knobs.
#include <memory>
#include <string>

#include "commands.h"
#include "graspkit/nets/model_lookup.h"
#include "graspkit/pipeline/detect_run.h"
#include "graspkit/pipeline/pipeline_input_files.h"
#include "nets_flags.h"

namespace graspkit::cli {

namespace {
struct Opts {
  InputFlags input;     // RGB, --depth, ..., --background
  DetectRunParams run;  // --top, -o, --device, --threads
  InferenceFlags inference;
  std::string model, variant = "fused", objects = "mask";
  double mask_threshold = -1.0;  // < 0: the model's
  double object_height_mm = 1000.0 * DefaultDepthObjectParams().height_threshold_m;
  int min_object_px = PipelineParams{}.min_object_area_px;
  bool json = false;
};

// The lab's knobs: the ablation variants, the raw inference levers, the object thresholds.
void AddLabOptions(CLI::App* cmd, Opts& o) {
  cmd->add_option("--top", o.run.top, "Ranked grasps to print (default 5) and draw")
      ->check(IntRange(1, 1000));
  cmd->add_option("--device", o.run.pipeline.detector.device, "cpu, cuda or cuda:N");
  o.inference.AddLevers(cmd);
  cmd->add_option("--mask-threshold", o.mask_threshold, "Object pixels: probability above this (default 0.5)")
      ->check(FiniteRange(0.0, 0.99));
  cmd->add_option("--min-object-px", o.min_object_px, "Smaller instances are no object")->check(IntRange(1, 1000000));
  cmd->add_option("--object-height-mm", o.object_height_mm, "With --objects depth: height above the table, mm")
      ->check(FiniteRange(0.5, 100.0))
      ->needs("--objects");
}

// The checks of the flags together, before any file is read.
void CheckDetectFlags(const Opts& o, const CLI::App& cmd) {
  if (o.objects == "depth" && o.input.files.depth.empty())
    throw UsageError("--objects depth needs --depth (with --camera and --hand-eye)");
  if (o.objects != "depth" && Given(cmd, "--object-height-mm")) {
    throw UsageError("--object-height-mm is for --objects depth, not --objects " + o.objects);
  }
  if (o.objects == "depth" && o.variant == "stage1") {
    throw UsageError(
        "--objects depth has nothing to do with --variant stage1 (the top grasp of the whole image)");
  }
  if (!o.run.drawn.empty()) CheckImageOutput("-o", o.run.drawn);
}
}  // namespace

void RegisterDetect(CLI::App& app, Tier tier) {
  const bool lab = tier == Tier::kLab;
  auto* cmd = app.add_subcommand("detect", "Detect a grasp per object in one RGB image; with depth, the robot pose");
  auto o = std::make_shared<Opts>();
  cmd->add_option("RGB", o->input.files.rgb, "Colour image")->required();
  cmd->add_option("--model", o->model, "Checkpoint (default: $GRASPKIT_MODEL or the shipped model)");
  cmd->add_option("-o,--out", o->run.drawn, "Draw the objects and their grasps into this PNG");
  o->input.Add(cmd);
  cmd->add_option("--variant", o->variant,
                  lab ? "Grasp per object: stage1, selected, fused (default) or refined"
                      : "Grasp per object: fused (default) or refined (also follows the object's outline)")
      ->check(lab ? CLI::IsMember({"stage1", "selected", "fused", "refined"}) : CLI::IsMember({"fused", "refined"}));
  o->inference.AddAccurate(cmd);
  cmd->add_option("--objects", o->objects, "Objects from the model's mask (default) or from depth (above the table)")
      ->check(CLI::IsMember({"mask", "depth"}));
  cmd->add_option("--threads", o->run.pipeline.detector.threads, "Threads (1 to 256)")->check(Threads());
  cmd->add_flag("--json", o->json, "Print JSON");
  if (lab) AddLabOptions(cmd, *o);
  cmd->callback([o, cmd] {
    CheckDetectFlags(*o, *cmd);
    const PipelineInput input = o->input.Read();  // every file before the model
    PipelineParams& params = o->run.pipeline;
    params.model = nets::ResolveModelPath(o->model);
    params.variant = ParseGraspVariant(o->variant);
    if (o->mask_threshold >= 0) params.mask_threshold = o->mask_threshold;
    params.min_object_area_px = o->min_object_px;
    params.objects = ParseObjectSource(o->objects);
    params.depth_objects.height_threshold_m = o->object_height_mm / 1000.0;
    params.depth_objects.min_area_px = o->min_object_px;
    o->run.inference = o->inference.Build(params.detector);
    o->run.accurate = o->inference.accurate;
    o->run.draw_ranked = Given(*cmd, "--top");
    const DetectRunResult r = RunDetection(input, o->run);
    PrintReport(o->json, DetectRunJson(r, o->run, o->input.files.rgb.string()), FormatDetectRun(r, o->run));
  });
}

}  // namespace graspkit::cli
