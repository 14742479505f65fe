// graspkit demo: the whole loop on a built-in scene (graspkit/benchmarks/simulated_demo.h); with
// --rgb/--depth/--camera/--hand-eye the detection-to-joints part on the user's own image; with
// --box the box-on-a-table demo (cmd_pose.cpp).
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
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
namespace fs = std::filesystem;

struct DemoOpts {
  BoxDemoOpts box_opts;
  PipelineInputFiles files;  // --rgb, --depth, --camera, --hand-eye
  std::string out_dir = "demo-out";
  int objects = 4, threads = 2;
  std::uint32_t seed = 1;
  bool box = false;
};

#ifdef GRASPKIT_HAS_NETS

// The model the demo runs, checked before any work.
fs::path DemoModel(const std::string& flag) {
  const fs::path model = nets::ResolveModelPath(flag);
  if (!fs::is_regular_file(model)) throw DataError("--model: no such model file: " + model.string());
  return model;
}

// The user's own image: detection → base frame → joints, no simulation.
void RunImageDemoCommand(const DemoOpts& o) {
  PipelineInputFiles files = o.files;
  files.robot = o.box_opts.robot;
  files.tool_m = o.box_opts.tool_m;
  std::vector<std::string> warnings;
  const PipelineInput input = ReadPipelineInput(files, &warnings);
  for (const std::string& w : warnings) std::fprintf(stderr, "graspkit: warning: %s\n", w.c_str());
  PipelineParams params;
  params.model = DemoModel(o.box_opts.model);
  params.detector.threads = o.threads;
  PrepareOutputFolder("-o", o.out_dir);
  const ImageDemoResult demo = RunImageDemo(input, params, o.out_dir);
  const std::string image = o.files.rgb.string();
  if (o.box_opts.json) return PrintJson(ImageDemoJson(demo, image));
  std::fputs(FormatImageDemo(demo, image).c_str(), stdout);
}

#ifdef GRASPKIT_HAS_SIM
// The built-in scene: objects in the simulated cell, the pipeline, the best grasp executed.
void RunSimDemo(const DemoOpts& o) {
  CellOpts cell;
  cell.robot = o.box_opts.robot;
  sim::SimulatedDemoParams p;
  p.scene = SceneFrom(cell);
  p.objects = o.objects;
  p.seed = o.seed;
  p.pipeline.model = DemoModel(o.box_opts.model);
  p.pipeline.detector.threads = o.threads;
  p.out_dir = o.out_dir;
  try {
    p.Validate();
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--objects: ") + e.what());
  }
  PrepareOutputFolder("-o", o.out_dir);
  const sim::SimulatedDemoResult r = sim::RunSimulatedDemo(p);
  if (o.box_opts.json) {
    PrintJson(sim::SimulatedDemoJson(r));
  } else {
    std::printf("%s", sim::FormatSimulatedDemo(r, o.seed).c_str());
  }
}
#endif
#endif  // GRASPKIT_HAS_NETS

}  // namespace

void RegisterDemo(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "demo", "The whole loop in the simulator: objects on a table, a grasp for each, the best one lifted");
  auto o = std::make_shared<DemoOpts>();
  auto* out = cmd->add_option("-o,--out", o->out_dir, "Folder for the pictures (default demo-out)");
  auto* model = cmd->add_option("--model", o->box_opts.model, "Detector model (default: the shipped one)");
  auto* objects = cmd->add_option("--objects", o->objects, "How many objects on the table (default 4)")
                      ->check(IntRange(1, 9));
  auto* seed = cmd->add_option("--seed", o->seed, "Seed of the table's layout (default 1)")
                   ->check(Seed(std::numeric_limits<std::uint32_t>::max()));
  cmd->add_option("--threads", o->threads, "Threads of the detector (default 2)")->check(Threads());
  cmd->add_option("--robot", o->box_opts.robot, "Arm: ur5 or ur5e")->check(CLI::IsMember({"ur5", "ur5e"}));
  cmd->add_flag("--json", o->box_opts.json, "Print JSON");
  auto* box = cmd->add_flag("--box", o->box, "A box on a table instead: a synthetic image, no simulation");
  auto* reference = cmd->add_flag("--reference", o->box_opts.reference, "With the box: its known grasp, no model");
  reference->excludes(model);
  cmd->add_option("--tool-m", o->box_opts.tool_m, "Flange to gripper centre, metres (box and own image)")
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
    BoxDemoOpts b = o->box_opts;
    b.out_dir = out->count() > 0 ? o->out_dir : "";
    if (o->box || o->box_opts.reference) return RunBoxDemoCommand(b);
#ifndef GRASPKIT_HAS_NETS
    if (!o->files.rgb.empty()) throw UsageError("--rgb: this graspkit was built without the detector");
    RunBoxDemoCommand(b);  // without the detector only the box demo remains
#else
    if (!o->files.rgb.empty()) return RunImageDemoCommand(*o);
#ifdef GRASPKIT_HAS_SIM
    RunSimDemo(*o);
#else
    RunBoxDemoCommand(b);  // without the simulator the box demo stands in
#endif
#endif
  });
}

}  // namespace graspkit::cli
