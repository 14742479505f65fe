// graspkit demo: the whole loop on a built-in scene (graspkit/benchmarks/simulated_demo.h); with
// --rgb/--depth/--camera/--hand-eye the detection-to-joints part on the user's own image
// (graspkit/pipeline/image_demo.h); with --box the box-on-a-table demo (graspkit/pipeline/box_demo.h).
#include <memory>
#include <string>

#include "commands.h"
#include "graspkit/pipeline/box_demo.h"
#include "graspkit/pipeline/pipeline_input_files.h"
#ifdef GRASPKIT_HAS_NETS
#include "graspkit/nets/model_lookup.h"
#include "graspkit/pipeline/image_demo.h"
#endif
#if defined(GRASPKIT_HAS_NETS) && defined(GRASPKIT_HAS_SIM)
#include "graspkit/benchmarks/simulated_demo.h"
#endif

namespace graspkit::cli {
namespace {

struct DemoOpts {
  BoxDemoParams box;         // --robot, --tool-m, --reference (all three demos take the arm)
  PipelineInputFiles files;  // --rgb, --depth, --camera, --hand-eye
  std::string out_dir = "demo-out", model;
  int objects = 4, threads = 2;
  std::uint32_t seed = 1;
  bool box_demo = false, json = false;
};

// A box on a table seen by an overhead RGB-D camera, the detector's (or the reference) grasp
// mapped to the base frame, and the joints; the pictures only when -o is given.
void RunBoxDemoCommand(const DemoOpts& o, const std::string& out_dir) {
  if (!out_dir.empty()) PrepareOutputFolder("-o", out_dir);
  BoxDemoParams params = o.box;
#ifdef GRASPKIT_HAS_NETS
  if (!params.reference) params.model = nets::ResolveModelPath(o.model);
#else
  if (!o.model.empty()) throw UsageError("--model: this graspkit was built without the detector");
#endif
  const BoxDemoResult demo = RunBoxDemo(params);
  if (!out_dir.empty()) WriteBoxDemoFolder(demo, out_dir);
  std::string text = FormatBoxDemoReport(demo);
  if (!out_dir.empty()) text += "wrote r.png d.tiff grasp.png camera.json X_BC.json to " + out_dir + "\n";
  PrintReport(o.json, BoxDemoToJson(demo), text);
}

#ifdef GRASPKIT_HAS_NETS

// The user's own image: detection → base frame → joints, no simulation.
void RunImageDemoCommand(const DemoOpts& o) {
  PipelineInputFiles files = o.files;
  files.robot = o.box.robot;
  files.tool_m = o.box.tool_m;
  const PipelineInput input = ReadInput(files);
  PipelineParams params;
  params.model = nets::ResolveModelFile(o.model);
  params.detector.threads = o.threads;
  PrepareOutputFolder("-o", o.out_dir);
  const ImageDemoResult demo = RunImageDemo(input, params, o.out_dir);
  const std::string image = o.files.rgb.string();
  PrintReport(o.json, ImageDemoJson(demo, image), FormatImageDemo(demo, image));
}

#ifdef GRASPKIT_HAS_SIM
// The built-in scene: objects in the simulated cell, the pipeline, the best grasp executed.
void RunSimDemo(const DemoOpts& o) {
  sim::CellSpec cell;
  cell.robot = o.box.robot;
  sim::SimulatedDemoParams p;
  p.scene = SceneFrom(cell);
  p.objects = o.objects;
  p.seed = o.seed;
  p.pipeline.model = nets::ResolveModelFile(o.model);
  p.pipeline.detector.threads = o.threads;
  p.out_dir = o.out_dir;
  ForFlag("--objects", [&] { p.Validate(); });
  PrepareOutputFolder("-o", o.out_dir);
  const sim::SimulatedDemoResult r = sim::RunSimulatedDemo(p);
  PrintReport(o.json, sim::SimulatedDemoJson(r), sim::FormatSimulatedDemo(r, o.seed));
}
#endif
#endif  // GRASPKIT_HAS_NETS

}  // namespace

void RegisterDemo(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "demo", "The whole loop in the simulator: objects on a table, a grasp for each, the best one lifted");
  auto o = std::make_shared<DemoOpts>();
  auto* out = cmd->add_option("-o,--out", o->out_dir, "Folder for the pictures (default demo-out)");
  auto* model = cmd->add_option("--model", o->model, "Detector model (default: the shipped one)");
  auto* objects = cmd->add_option("--objects", o->objects, "How many objects on the table (default 4)")
                      ->check(IntRange(1, 9));
  auto* seed = cmd->add_option("--seed", o->seed, "Seed of the table's layout (default 1)")->check(Seed32());
  cmd->add_option("--threads", o->threads, "Threads of the detector (default 2)")->check(Threads());
  cmd->add_option("--robot", o->box.robot, "Arm: ur5 or ur5e")->check(CLI::IsMember({"ur5", "ur5e"}));
  cmd->add_flag("--json", o->json, "Print JSON");
  auto* box =
      cmd->add_flag("--box", o->box_demo, "A box on a table instead: a synthetic image, no simulation");
  auto* reference = cmd->add_flag("--reference", o->box.reference, "With the box: its known grasp, no model");
  reference->excludes(model);
  cmd->add_option("--tool-m", o->box.tool_m, "Flange to gripper centre, metres (box and own image)")
      ->check(FiniteRange(0.0, 0.5));
  auto* rgb = cmd->add_option("--rgb", o->files.rgb, "Your own colour image instead (no simulation)");
  auto* depth = cmd->add_option("--depth", o->files.depth, "With --rgb: its depth, float32 TIFF in metres");
  auto* camera = cmd->add_option("--camera", o->files.camera, "With --rgb: the camera's intrinsics (JSON)");
  auto* hand_eye = cmd->add_option("--hand-eye", o->files.hand_eye, "With --rgb: the camera in the robot base (JSON)");
  rgb->needs(depth)->needs(camera)->needs(hand_eye);
  for (CLI::Option* opt : {depth, camera, hand_eye}) opt->needs(rgb);
  for (CLI::Option* opt : {rgb, objects, seed}) opt->excludes(box)->excludes(reference);
  rgb->excludes(objects)->excludes(seed);
  cmd->callback([o, out] {
    const std::string box_out = out->count() > 0 ? o->out_dir : "";
    if (o->box_demo || o->box.reference) return RunBoxDemoCommand(*o, box_out);
#ifndef GRASPKIT_HAS_NETS
    if (!o->files.rgb.empty()) throw UsageError("--rgb: this graspkit was built without the detector");
    RunBoxDemoCommand(*o, box_out);  // without the detector only the box demo remains
#else
    if (!o->files.rgb.empty()) return RunImageDemoCommand(*o);
#ifdef GRASPKIT_HAS_SIM
    RunSimDemo(*o);
#else
    RunBoxDemoCommand(*o, box_out);  // without the simulator the box demo stands in
#endif
#endif
  });
}

}  // namespace graspkit::cli
