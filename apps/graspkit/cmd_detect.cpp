// graspkit detect: the pipeline (graspkit/pipeline) on one image — a grasp per object, the ranked
// grasps, printed and optionally drawn; with depth, intrinsics and hand-eye each object's
// base-frame pose; with a robot too, the joints that reach it. The lab adds the tuning knobs.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "nets_flags.h"

#ifdef GRASPKIT_HAS_NETS
#include "graspkit/nets/inference_detector.h"
#include "graspkit/nets/model_lookup.h"
#include "graspkit/pipeline/grasp_pipeline.h"
#include "graspkit/pipeline/object_report.h"
#include "graspkit/pipeline/pipeline_input_files.h"

namespace graspkit::cli {

namespace {
struct Opts {
  PipelineInputFiles files;  // the input's flags, as ReadPipelineInput takes them
  std::string model, out, device = "cpu", current, variant = "fused", tta = "none", objects = "mask";
  int top = 5, threads = 2;
  ZoomFlags zoom;
  double mask_threshold = -1.0;  // < 0: the model's
  double object_height_mm = 1000.0 * DefaultDepthObjectParams().height_threshold_m;
  int min_object_px = PipelineParams{}.min_object_area_px;
  bool json = false, accurate = false;
};

// The lab's knobs: the ablation variants, the raw inference levers, the object thresholds.
void AddLabOptions(CLI::App* cmd, Opts& o) {
  cmd->add_option("--top", o.top, "Ranked grasps to print (default 5) and draw")->check(IntRange(1, 1000));
  cmd->add_option("--device", o.device, "cpu, cuda or cuda:N");
  cmd->add_option("--tta", o.tta, "Test-time augmentation: none or flips")
      ->check(CLI::IsMember({"none", "flips"}))
      ->excludes("--accurate");
  o.zoom.Add(cmd);
  o.zoom.zoom->excludes("--accurate");
  cmd->add_option("--mask-threshold", o.mask_threshold, "Object pixels: probability above this (default 0.5)")
      ->check(FiniteRange(0.0, 0.99));
  cmd->add_option("--min-object-px", o.min_object_px, "Smaller instances are no object")->check(IntRange(1, 1000000));
  cmd->add_option("--object-height-mm", o.object_height_mm, "With --objects depth: height above the table, mm")
      ->check(FiniteRange(0.5, 100.0))
      ->needs("--objects");
}
}  // namespace

void RegisterDetect(CLI::App& app, Tier tier) {
  const bool lab = tier == Tier::kLab;
  auto* cmd = app.add_subcommand("detect", "Detect a grasp per object in one RGB image; with depth, the robot pose");
  auto o = std::make_shared<Opts>();
  PipelineInputFiles& f = o->files;
  f.depth_scale_name = kDepthScaleFlag;
  cmd->add_option("RGB", f.rgb, "Colour image")->required();
  cmd->add_option("--model", o->model, "Checkpoint (default: $GRASPKIT_MODEL or the shipped model)");
  cmd->add_option("-o,--out", o->out, "Draw the objects and their grasps into this PNG");
  auto* depth = cmd->add_option("--depth", f.depth, "Depth image: float32 TIFF in metres, or 16-bit PNG");
  AddDepthScaleOption(cmd, f.depth_scale)->needs(depth);
  auto* camera = cmd->add_option("--camera", f.camera, "Camera intrinsics JSON");
  auto* hand_eye = cmd->add_option("--hand-eye", f.hand_eye, "Hand-eye JSON: the camera in the robot base");
  depth->needs(camera)->needs(hand_eye);
  camera->needs(depth);
  hand_eye->needs(depth);
  auto* robot = cmd->add_option("--robot", f.robot, "Plan the joints of this arm: ur5 or ur5e")->needs(depth);
  cmd->add_option("--tool-m", f.tool_m, "Flange to gripper centre, metres (default 0.15)")
      ->check(FiniteRange(0.0, 0.5))
      ->needs(robot);
  cmd->add_option("--current", o->current, "The arm's joints now, \"q1 ... q6\" in radians (default: home)")->needs(robot);
  cmd->add_option("--background", f.background, "Image of the empty scene: what matches it is ignored");
  cmd->add_option("--variant", o->variant,
                  lab ? "Grasp per object: stage1, selected, fused (default) or refined"
                      : "Grasp per object: fused (default) or refined (also follows the object's outline)")
      ->check(lab ? CLI::IsMember({"stage1", "selected", "fused", "refined"}) : CLI::IsMember({"fused", "refined"}));
  cmd->add_flag("--accurate", o->accurate, kAccurateHelp);
  cmd->add_option("--objects", o->objects, "Objects from the model's mask (default) or from depth (above the table)")
      ->check(CLI::IsMember({"mask", "depth"}));
  cmd->add_option("--threads", o->threads, "Threads (1 to 256)")->check(Threads());
  cmd->add_flag("--json", o->json, "Print JSON");
  if (lab) AddLabOptions(cmd, *o);
  cmd->callback([o, cmd] {
    const auto given = [cmd](const char* name) {
      const CLI::Option* opt = cmd->get_option_no_throw(name);
      return opt != nullptr && opt->count() > 0;
    };
    PipelineInputFiles& f = o->files;
    if (o->objects == "depth" && f.depth.empty()) throw UsageError("--objects depth needs --depth (with --camera and --hand-eye)");
    if (o->objects != "depth" && given("--object-height-mm")) {
      throw UsageError("--object-height-mm is for --objects depth, not --objects " + o->objects);
    }
    if (o->objects == "depth" && o->variant == "stage1") {
      throw UsageError("--objects depth has nothing to do with --variant stage1 (the top grasp of the whole image)");
    }
    if (!o->out.empty()) {
      CheckImageOutput("-o", o->out);
      CheckOutputFile(o->out);
    }
    if (!o->current.empty()) {
      const std::vector<double> q = ParseNumbers(o->current, "--current", 6, "\"q1 ... q6\" (rad)");
      f.q_current = Eigen::Map<const JointVector>(q.data());
    }
    std::vector<std::string> warnings;
    const PipelineInput input = ReadPipelineInput(f, &warnings);  // every file before the model
    for (const std::string& w : warnings) std::fprintf(stderr, "graspkit: warning: %s\n", w.c_str());
    PipelineParams params;
    params.model = nets::ResolveModelPath(o->model);
    params.detector = Options(o->device, o->threads);
    params.variant = ParseGraspVariant(o->variant);
    if (o->mask_threshold >= 0) params.mask_threshold = o->mask_threshold;
    params.min_object_area_px = o->min_object_px;
    params.objects = ParseObjectSource(o->objects);
    params.depth_objects.height_threshold_m = o->object_height_mm / 1000.0;
    params.depth_objects.min_area_px = o->min_object_px;
    nets::InferenceOptions inference = nets::AccurateInference(params.detector);
    if (!o->accurate) {
      inference.tta = nets::ParseTtaMode(o->tta);
      inference.zoom = o->zoom.Build();
    }
    GraspPipeline pipeline(nets::CreateInferenceDetector(params.model, inference), params);
    const PipelineResult r = pipeline.Run(input);
    if (!o->out.empty()) {
      cv::Mat canvas = input.bgr.clone();
      if (given("--top")) DrawRankedGrasps(canvas, r, o->top);
      DrawPipelineResult(canvas, r);
      WriteImageAtomic(o->out, canvas);
    }
    if (o->json) {
      nlohmann::json j = PipelineResultToJson(r, o->top);
      j["image"] = f.rgb.string();
      j["model"] = params.model.string();
      j["variant"] = ToString(params.variant);
      j["inference"] = nets::ScoredVariantName(ToString(params.variant), inference);
      j["accurate"] = o->accurate;
      j["tta"] = nets::ToString(inference.tta);
      j["zoom"] = {{"mode", nets::ToString(inference.zoom.mode)}};
      j["output"] = o->out.empty() ? nlohmann::json(nullptr) : nlohmann::json(o->out);
      return PrintJson(j);
    }
    std::printf("%s, variant %s\n%s", pipeline.Describe().c_str(), ToString(params.variant),
                FormatPipelineResult(r, o->top).c_str());
    if (!o->out.empty()) std::printf("drawn to %s\n", o->out.c_str());
  });
}

}  // namespace graspkit::cli

#endif
