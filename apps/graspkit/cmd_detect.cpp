// graspkit detect: the pipeline (graspkit/pipeline) on one image — a grasp per object (stage 1,
// selection on the object's mask, eq 11's fusion with its box), the ranked grasps, printed and
// optionally drawn; with depth, intrinsics and hand-eye, each object's base-frame pose; with a
// robot too, the joints that reach it.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "nets_flags.h"
#include "graspkit/config/json_config.h"
#include "graspkit/core/angles.h"
#include "graspkit/data/cornell.h"
#include "graspkit/vision/draw.h"

#ifdef GRASPKIT_HAS_NETS
#include "graspkit/pipeline/grasp_pipeline.h"
#include "graspkit/pipeline/object_report.h"
#include "graspkit/nets/model_lookup.h"
#include "graspkit/nets/inference_detector.h"
#endif

namespace graspkit::cli {

#ifdef GRASPKIT_HAS_NETS

void RegisterDetect(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "detect", "Detect grasps in one RGB image: print the best, optionally draw them; with --depth, --camera and "
                "--hand-eye also the base-frame pose, with --robot the joints");
  struct Opts {
    std::string rgb, model, out, device = "cpu", depth, camera, hand_eye, robot, current, background;
    std::string variant = "fused", tta = "none", objects = "mask";
    int top = 5, threads = 2;
    ZoomFlags zoom;
    double tool_m = 0.15, depth_scale = 0.0;  // depth_scale 0: not given
    double mask_threshold = -1.0;              // < 0: the model's
    double object_height_mm = 1000.0 * DefaultDepthObjectParams().height_threshold_m;
    int min_object_px = PipelineParams{}.min_object_area_px;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("RGB", o->rgb, "Image")->required();
  cmd->add_option("--model", o->model, "Checkpoint (default: $GRASPKIT_MODEL or the shipped models/default.pt)");
  cmd->add_option("-o,--out", o->out, "Draw the grasps on the image and write it here (.png)");
  auto* top = cmd->add_option("--top", o->top, "How many of the ranked grasps to print (default 5) and draw (only when given)")
                  ->check(IntRange(1, 1000));
  cmd->add_option("--threads", o->threads, "Threads (1 to 256)")->check(Threads());
  cmd->add_option("--device", o->device, "cpu | cuda | cuda:N");
  auto* depth = cmd->add_option(
      "--depth", o->depth, "Depth image, the size of RGB: float32 TIFF in metres, or 16-bit PNG (with --depth-scale)");
  AddDepthScaleOption(cmd, o->depth_scale)->needs(depth);
  auto* camera =
      cmd->add_option("--camera", o->camera, "Intrinsics JSON {fx, fy, cx, cy, width, height[, distortion]}");
  auto* hand_eye = cmd->add_option("--hand-eye", o->hand_eye, "Hand-eye JSON: X_BC as a 4x4 (camera in base)");
  depth->needs(camera)->needs(hand_eye);
  camera->needs(depth);
  hand_eye->needs(depth);
  auto* robot = cmd->add_option("--robot", o->robot, "Arm whose joints reach each grasp: ur5 or ur5e")->needs(depth);
  cmd->add_option("--tool-m", o->tool_m, "Flange to gripper centre point along the flange's z axis, metres")
      ->check(FiniteRange(0.0, 0.5))
      ->needs(robot);
  cmd->add_option("--current", o->current, "\"q1 ... q6\" (rad): the arm's joints now (default: home)")
      ->needs(robot);
  cmd->add_option("--background", o->background,
                  "Image of the empty scene, the size of RGB: what matches it is masked out before detection");
  cmd->add_option("--variant", o->variant,
                  "Which grasp each object gets: stage1 (the top-ranked of the image), selected (the best on "
                  "the object's mask), fused (selected, angle fused with the object box; default), refined (fused, then the object mask's axis and the centre "
                  "of its chord)")
      ->check(CLI::IsMember({"stage1", "selected", "fused", "refined"}));
  cmd->add_option("--tta", o->tta,
                  "Test-time augmentation: none or flips (+ the three mirrors, pooled by agreement; 4x the time)")
      ->check(CLI::IsMember({"none", "flips"}));
  o->zoom.Add(cmd);
  cmd->add_option("--mask-threshold", o->mask_threshold,
                  "Object pixels: the segmentation branch's probability above this (0 to 1; default: the model's, 0.5)")
      ->check(FiniteRange(0.0, 0.99));
  cmd->add_option("--min-object-px", o->min_object_px,
                  "Mask instances smaller than this many pixels are no object (1 to 1000000)")
      ->check(IntRange(1, 1000000));
  auto* objects = cmd->add_option("--objects", o->objects,
                                  "Where the objects come from: mask (the segmentation branch's instances; default) "
                                  "or depth (what stands above the table plane in --depth; needs --camera)")
                      ->check(CLI::IsMember({"mask", "depth"}));
  auto* height = cmd->add_option("--object-height-mm", o->object_height_mm,
                  "With --objects depth: a pixel is an object's when it stands this far above the table (0.5 to 100 mm; "
                  "default 5)")
      ->check(FiniteRange(0.5, 100.0))
      ->needs(objects);
  cmd->add_flag("--json", o->json, "Print JSON");
  cmd->callback([o, top, height] {
    if (o->objects == "depth" && o->depth.empty()) {
      throw UsageError("--objects depth needs --depth (with --camera and --hand-eye)");
    }
    if (o->objects != "depth" && height->count() > 0) {
      throw UsageError("--object-height-mm is for --objects depth, not --objects " + o->objects);
    }
    if (o->objects == "depth" && o->variant == "stage1") {
      throw UsageError("--objects depth has nothing to do with --variant stage1 (the top grasp of the whole image)");
    }
    if (!o->out.empty()) {
      CheckImageOutput("-o", o->out);
      CheckOutputFile(o->out);
    }
    PipelineInput input;
    input.bgr = ReadRgbImage(o->rgb);
    if (!o->depth.empty()) {
      const CameraIntrinsics K = IntrinsicsFromJson(ReadJsonFile(o->camera));
      input.camera = K;
      input.X_BC = HandEyeFromJson(ReadJsonFile(o->hand_eye));
      input.depth = ReadCameraDepth(o->depth, K, o->depth_scale);
    }
    if (!o->robot.empty()) {
      Eigen::Isometry3d X_FT = Eigen::Isometry3d::Identity();
      X_FT.translation().z() = o->tool_m;
      input.robot = RobotModel::FromName(o->robot).WithTool(X_FT);
      if (!o->current.empty()) {
        const std::vector<double> q = ParseNumbers(o->current, "--current", 6, "\"q1 ... q6\" (rad)");
        input.q_current = Eigen::Map<const JointVector>(q.data());
      }
    }
    if (!o->background.empty()) input.background = ReadRgbImage(o->background);
    // Every input fits together before the model is loaded.
    CheckPipelineInput(input);
    PipelineParams params;
    params.model = nets::ResolveModelPath(o->model);
    params.detector.device = o->device;
    params.detector.threads = o->threads;
    params.variant = ParseGraspVariant(o->variant);
    if (o->mask_threshold >= 0) params.mask_threshold = o->mask_threshold;
    params.min_object_area_px = o->min_object_px;
    params.objects = ParseObjectSource(o->objects);
    params.depth_objects.height_threshold_m = o->object_height_mm / 1000.0;
    params.depth_objects.min_area_px = o->min_object_px;
    nets::InferenceOptions inference;
    inference.detector = params.detector;
    inference.tta = nets::ParseTtaMode(o->tta);
    inference.zoom = o->zoom.Build();
    GraspPipeline pipeline(nets::CreateInferenceDetector(params.model, inference), params);
    const PipelineResult r = pipeline.Run(input);
    std::vector<Grasp> grasps = r.ranked;
    if (static_cast<int>(grasps.size()) > o->top) grasps.resize(o->top);
    if (!o->out.empty()) {
      cv::Mat canvas = input.bgr.clone();
      if (top->count() > 0) {
        // The ranked list under the objects' grasps, thin, the best last so that it stays on top.
        DrawStyle thin;
        thin.thickness_px = 1;
        DrawGrasps(canvas, std::vector<Grasp>(grasps.rbegin(), grasps.rend()), thin);
      }
      DrawPipelineResult(canvas, r);
      WriteImageAtomic(o->out, canvas);
    }
    if (o->json) {
      nlohmann::json list = nlohmann::json::array(), objects = nlohmann::json::array();
      for (const Grasp& g : grasps) list.push_back(GraspToJson(g));
      for (const ObjectGrasp& obj : r.objects) objects.push_back(ObjectGraspToJson(obj));
      PrintJson({{"image", o->rgb},
                 {"model", params.model.string()},
                 {"variant", ToString(params.variant)},
                 {"tta", o->tta},
                 {"zoom", {{"mode", o->zoom.mode}}},
                 {"grasps", list},
                 {"objects", objects},
                 {"object_source", r.object_source},
                 {"foreground_fraction", r.foreground_fraction ? nlohmann::json(*r.foreground_fraction)
                                                               : nlohmann::json(nullptr)},
                 {"model_ms", r.detection.model_ms},
                 {"plan_ms", r.plan_ms},
                 {"ms", {{"detect", r.detection.total_ms}, {"plan", r.plan_ms}, {"total", r.total_ms}}},
                 {"output", o->out.empty() ? nlohmann::json(nullptr) : nlohmann::json(o->out)}});
      return;
    }
    std::printf("%s\n%zu grasp(s) in %.1f ms (model %.1f ms)\n", pipeline.Describe().c_str(), grasps.size(),
                r.detection.total_ms, r.detection.model_ms);
    if (r.foreground_fraction) std::printf("background masked: %.1f%% of the image kept\n", 100 * *r.foreground_fraction);
    std::printf("%-4s %8s %8s %8s %8s %9s %7s\n", "rank", "x", "y", "w", "h", "theta_deg", "score");
    for (size_t i = 0; i < grasps.size(); ++i) {
      const Grasp& g = grasps[i];
      std::printf("%-4zu %8.1f %8.1f %8.1f %8.1f %9.1f %7.3f\n", i + 1, g.x, g.y, g.w, g.h, RadToDeg(g.theta), g.score);
    }
    std::printf("%zu object(s) (from %s), variant %s\n", r.objects.size(), r.object_source.c_str(),
                ToString(params.variant));
    for (const ObjectGrasp& obj : r.objects) std::printf("%s", FormatObjectGrasp(obj).c_str());
    if (!o->out.empty()) std::printf("drawn to %s\n", o->out.c_str());
  });
}

#endif

}  // namespace graspkit::cli
