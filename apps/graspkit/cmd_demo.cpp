// graspkit demo: the whole loop on a built-in scene — several objects in the simulated cell, the
// pipeline with the shipped model (stage 1, masks, stage 2, base-frame poses, IK), the best grasp
// executed in simulation (graspkit/sim_detector/clutter.h's step), the annotated image and the
// platform torque written. With --rgb/--depth/--camera/--hand-eye the detection-to-joints part on
// the user's own image; with --box today's box-on-a-table demo (cmd_pose.cpp).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "commands.h"
#include "graspkit/config/json_config.h"
#include "graspkit/core/angles.h"
#include "graspkit/core/kinematics/robot_model.h"
#include "graspkit/core/text.h"
#include "graspkit/data/cornell.h"
#ifdef GRASPKIT_HAS_NETS
#include "graspkit/nets/model_lookup.h"
#include "graspkit/pipeline/grasp_pipeline.h"
#include "graspkit/pipeline/object_report.h"
#include "graspkit/pipeline/pipeline_input_files.h"
#endif
#if defined(GRASPKIT_HAS_NETS) && defined(GRASPKIT_HAS_SIM)
#include "graspkit/sim/grasp_trial.h"
#include "graspkit/sim_detector/clutter.h"
#include "graspkit/sim_detector/clutter_pipeline.h"
#include "graspkit/sim_detector/frame_image.h"
#endif

namespace graspkit::cli {
namespace {
namespace fs = std::filesystem;

struct DemoOpts {
  BoxDemoOpts box_opts;
  std::string out_dir = "demo-out", rgb, depth, camera, hand_eye, current;
  int objects = 4, threads = 2;
  std::uint32_t seed = 1;
  double depth_scale = 0.0;
  bool box = false;
};

#ifdef GRASPKIT_HAS_NETS

std::string JointsText(const JointVector& q) {
  std::string s;
  for (int i = 0; i < 6; ++i) Appendf(&s, "%s%.1f", i ? " " : "", RadToDeg(q[i]));
  return s;
}

// The model the demo runs: named by --model or found by the default search; a clear error when
// the file is not there, before any work.
fs::path DemoModel(const std::string& flag) {
  const fs::path model = nets::ResolveModelPath(flag);
  if (!fs::is_regular_file(model)) throw DataError("--model: no such model file: " + model.string());
  return model;
}

// θ1 → θ2 → the angle used, as one line.
std::string AngleText(const ObjectGrasp& o) {
  std::string s;
  Appendf(&s, "theta1 %.1f deg -> theta2 ", o.theta1_deg);
  if (o.theta2_deg) {
    Appendf(&s, "%.1f deg", *o.theta2_deg);
  } else {
    s += "none";
  }
  Appendf(&s, " -> %.1f deg (%s)", o.theta_deg, o.fused ? "fused" : "theta1 kept");
  return s;
}

// The user's own image: detection → base frame → joints, no simulation.
void RunImageDemo(const DemoOpts& o) {
  PipelineInputFiles files;
  files.rgb = o.rgb;
  files.depth = o.depth;
  files.depth_scale = o.depth_scale;
  files.camera = o.camera;
  files.hand_eye = o.hand_eye;
  files.robot = o.box_opts.robot;
  files.tool_m = o.box_opts.tool_m;
  if (!o.current.empty()) {
    const std::vector<double> q = ParseNumbers(o.current, "--current", 6, "\"q1 ... q6\" (rad)");
    files.q_current = Eigen::Map<const JointVector>(q.data());
  }
  std::vector<std::string> warnings;
  const PipelineInput input = ReadPipelineInput(files, &warnings);
  for (const std::string& w : warnings) std::fprintf(stderr, "graspkit: warning: %s\n", w.c_str());
  PipelineParams params;
  params.model = DemoModel(o.box_opts.model);
  params.detector.threads = o.threads;
  PrepareOutputFolder("-o", o.out_dir);
  GraspPipeline pipeline(params);
  const PipelineResult r = pipeline.Run(input);
  cv::Mat canvas = input.bgr.clone();
  DrawPipelineResult(canvas, r);
  const fs::path drawn = fs::path(o.out_dir) / "grasps.png";
  WriteImageAtomic(drawn, canvas);
  if (o.box_opts.json) {
    nlohmann::json objects = nlohmann::json::array();
    for (const ObjectGrasp& obj : r.objects) objects.push_back(ObjectGraspToJson(obj));
    PrintJson({{"model", pipeline.model().string()},
               {"image", o.rgb},
               {"objects", objects},
               {"executed", nullptr},
               {"files", {drawn.string()}},
               {"ms", r.total_ms}});
    return;
  }
  std::printf("graspkit demo: %s on %s (%.0f ms)\n", pipeline.Describe().c_str(), o.rgb.c_str(), r.total_ms);
  for (const ObjectGrasp& obj : r.objects) {
    std::printf("%s", FormatObjectGrasp(obj).c_str());
    if (obj.grasp) std::printf("  angle: %s\n", AngleText(obj).c_str());
  }
  std::printf("wrote %s\n", drawn.string().c_str());
}

#ifdef GRASPKIT_HAS_SIM

// Mz over the execution, through gnuplot, with the start of closing marked.
void PlotExecutionTorque(const fs::path& png, const sim::GraspTrialResult& trial, const std::string& object) {
  std::ostringstream data;
  for (size_t i = 0; i < trial.log.size(); i += 5) {  // every 10 ms is plenty for a plot
    data << trial.log[i].t << " " << trial.log[i].wrench.torque_Nm.z() << "\n";
  }
  std::ostringstream gp;
  gp << "set terminal pngcairo size 900,520 font ',11'\nset output 'torque.png'\n"
     << "set title \"Platform Z torque while grasping the " << object << "\"\n"
     << "set xlabel 'time (s)'\nset ylabel 'M_z (N m)'\nset grid\nset key top right\n"
     << "set arrow from " << trial.close_start_s << ", graph 0 to " << trial.close_start_s
     << ", graph 1 nohead dt 2 lc rgb 'gray40'\n"
     << "set label 'closing' at " << trial.close_start_s << ", graph 0.95 offset 0.5,0\n"
     << "plot 'mz.dat' using 1:2 with lines lw 2 title 'M_z'\n";
  GnuplotJob job;
  job.script = gp.str();
  job.inputs = {{"mz.dat", data.str()}};
  job.outputs = {{"torque.png", png}};
  RunGnuplot(job);
}

// The scene object under a grasp centre, or none.
std::optional<std::string> ObjectUnder(const sim::Scene& scene, const sim::RenderedFrame& frame, const Grasp& g) {
  const int k = frame.ObjectAt(g.x, g.y);
  if (k < 0 || k >= scene.num_objects()) return std::nullopt;
  return scene.object_name(k);
}

// The built-in scene: several objects, the whole pipeline, the best grasp executed.
void RunSimDemo(const DemoOpts& o, const CellOpts& cell) {
  sim::ClutterParams p;
  p.scene = SceneFrom(cell);
  p.objects = sim::ClutterObjectNames(p.scene.gripper.max_opening_m);
  p.objects_per_scene = o.objects;
  p.rounds = 1;
  p.seed = o.seed;
  try {
    p.Validate();
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--objects: ") + e.what());
  }
  const fs::path model = DemoModel(o.box_opts.model);
  PrepareOutputFolder("-o", o.out_dir);
  std::unique_ptr<sim::Scene> scene = sim::BuildClutterScene(p, 0);
  PipelineParams base;
  base.model = model;
  base.detector.threads = o.threads;
  GraspPipeline pipeline(sim::PipelineParamsForScene(*scene, p.trial, base));
  auto result = std::make_shared<PipelineResult>();
  const sim::ClutterStepResult step =
      sim::ClutterStep(*scene, sim::MakePipelineClutterPlanner(pipeline, false, result), p.trial);

  // The pictures.
  const fs::path dir(o.out_dir);
  std::vector<fs::path> files;
  const cv::Mat bgr = sim::BgrImageOf(step.frame);
  WriteImageAtomic(dir / "scene.png", bgr);
  files.push_back(dir / "scene.png");
  cv::Mat canvas = bgr.clone();
  DrawPipelineResult(canvas, *result);
  WriteImageAtomic(dir / "grasps.png", canvas);
  files.push_back(dir / "grasps.png");
  std::string plot_note;
  const ObjectGrasp* executed = nullptr;
  std::string executed_name = "none";
  double peak = 0.0;
  if (step.executed) {
    const Grasp& g = step.proposal.ranked.front().grasp;
    for (const ObjectGrasp& obj : result->objects) {
      if (obj.grasp && obj.grasp->x == g.x && obj.grasp->y == g.y && obj.grasp->score == g.score) executed = &obj;
    }
    executed_name = step.target >= 0 ? scene->object_name(step.target) : "the background";
    peak = sim::ZTorqueStats(step.trial.log, step.trial.close_start_s).peak_abs_mz_nm;
    try {
      PlotExecutionTorque(dir / "torque.png", step.trial, executed_name);
      files.push_back(dir / "torque.png");
    } catch (const DataError& e) {
      plot_note = OneLine(e.what());  // no gnuplot: the rest of the demo still stands
    }
  }
  std::vector<std::string> lifted;
  for (int i : step.lifted) lifted.push_back(scene->object_name(i));

  if (o.box_opts.json) {
    nlohmann::json objects = nlohmann::json::array();
    for (const ObjectGrasp& obj : result->objects) {
      nlohmann::json j = ObjectGraspToJson(obj);
      const std::optional<std::string> under = obj.grasp ? ObjectUnder(*scene, step.frame, *obj.grasp) : std::nullopt;
      j["scene_object"] = under ? nlohmann::json(*under) : nlohmann::json(nullptr);
      objects.push_back(j);
    }
    nlohmann::json file_list = nlohmann::json::array();
    for (const fs::path& f : files) file_list.push_back(f.string());
    nlohmann::json exec = nullptr;
    if (step.executed) {
      exec = {{"object", step.target >= 0 ? nlohmann::json(executed_name) : nlohmann::json(nullptr)},
              {"lifted", step.success()},
              {"lifted_objects", lifted},
              {"outcome", sim::ToString(step.trial.outcome)},
              {"peak_abs_mz_nm", peak},
              {"joints_rad", JointsJson(step.trial.q_grasp)}};
    }
    PrintJson({{"model", model.string()},
               {"scene_objects", [&] {
                  std::vector<std::string> names;
                  for (int i = 0; i < scene->num_objects(); ++i) names.push_back(scene->object_name(i));
                  return names;
                }()},
               {"objects", objects},
               {"executed", exec},
               {"failure", step.executed ? nlohmann::json(nullptr) : nlohmann::json(step.proposal.failure)},
               {"planning_ms", step.proposal.planning_ms},
               {"files", file_list},
               {"plot_skipped", plot_note.empty() ? nlohmann::json(nullptr) : nlohmann::json(plot_note)}});
    return;
  }
  std::printf("graspkit demo: %d objects in the simulated cell (%s), seed %u\n", scene->num_objects(),
              sim::DescribeCell(p.scene).c_str(), o.seed);
  std::printf("objects on the table:");
  for (int i = 0; i < scene->num_objects(); ++i) std::printf(" %s", scene->object_name(i).c_str());
  std::printf("\ndetector: %s; the pipeline took %.0f ms (detection %.0f ms)\n", pipeline.Describe().c_str(),
              result->total_ms, result->detection.total_ms);
  for (const ObjectGrasp& obj : result->objects) {
    std::printf("%s", FormatObjectGrasp(obj).c_str());
    if (obj.grasp) {
      const std::optional<std::string> under = ObjectUnder(*scene, step.frame, *obj.grasp);
      std::printf("  on: %s; angle: %s\n", under ? under->c_str() : "no object", AngleText(obj).c_str());
    }
  }
  if (!step.executed) {
    std::printf("no grasp to execute: %s\n", step.proposal.failure.c_str());
  } else {
    std::printf("executed: the best grasp (score %.3f), on %s", step.proposal.ranked.front().grasp.score,
                executed_name.c_str());
    if (executed) std::printf(", %s", AngleText(*executed).c_str());
    std::printf("\n  joints at the grasp (deg): %s\n", JointsText(step.trial.q_grasp).c_str());
    std::printf("  %s: %s%s; peak |Mz| %.4f N m from the start of closing\n",
                step.success() ? "lifted" : "not lifted", sim::ToString(step.trial.outcome),
                step.trial.message.empty() ? "" : (" (" + step.trial.message + ")").c_str(), peak);
  }
  std::printf("wrote");
  for (const fs::path& f : files) std::printf(" %s", f.string().c_str());
  std::printf("\n");
  if (!plot_note.empty()) std::printf("torque plot skipped: %s\n", plot_note.c_str());
}

#endif  // GRASPKIT_HAS_SIM
#endif  // GRASPKIT_HAS_NETS

}  // namespace

void RegisterDemo(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "demo",
      "The whole loop on a built-in scene: objects in the simulated cell, the detector's grasps, base-frame poses "
      "and joints, the best grasp executed and lifted (--box: a box on a table, no simulation)");
  auto o = std::make_shared<DemoOpts>();
  auto* out = cmd->add_option("-o,--out", o->out_dir,
                              "Write the pictures here (default demo-out; with --box: r.png, d.tiff, ... only when given)");
  auto* model = cmd->add_option("--model", o->box_opts.model,
                                "Detector model (default: $GRASPKIT_MODEL or the shipped models/default.pt)");
  auto* box = cmd->add_flag("--box", o->box, "Today's box-on-a-table demo (synthetic image, no simulation)");
  auto* reference = cmd->add_flag("--reference", o->box_opts.reference,
                                  "With the box: the scene's reference grasp instead of the detector's (implies --box)");
  reference->excludes(model);
  cmd->add_option("--robot", o->box_opts.robot, "Arm: ur5 or ur5e")->check(CLI::IsMember({"ur5", "ur5e"}));
  cmd->add_option("--tool-m", o->box_opts.tool_m,
                  "Flange to gripper centre point along the flange's z axis, metres (box and own image)")
      ->check(FiniteRange(0.0, 0.5));
  auto* n_objects = cmd->add_option("--objects", o->objects, "Objects in the built-in scene (default 4; at most the built-ins that fit the gripper, 8)")
                        ->check(IntRange(1, 9));
  auto* seed = cmd->add_option("--seed", o->seed, "Seed of the built-in scene's layout (default 1)")
                   ->check(Seed(std::numeric_limits<std::uint32_t>::max()));
  cmd->add_option("--threads", o->threads, "Threads of the detector (1 to 256)")->check(Threads());
  auto* rgb = cmd->add_option("--rgb", o->rgb, "Your own colour image instead of the built-in scene (no simulation)");
  auto* depth = cmd->add_option("--depth", o->depth, "With --rgb: its depth (float32 TIFF in metres, or 16-bit PNG with --depth-scale)");
  AddDepthScaleOption(cmd, o->depth_scale)->needs(depth);
  auto* camera = cmd->add_option("--camera", o->camera, "With --rgb: intrinsics JSON");
  auto* hand_eye = cmd->add_option("--hand-eye", o->hand_eye, "With --rgb: hand-eye JSON (X_BC, camera in base)");
  auto* current = cmd->add_option("--current", o->current, "With --rgb: \"q1 ... q6\" (rad), the arm's joints now");
  rgb->needs(depth)->needs(camera)->needs(hand_eye);
  for (CLI::Option* opt : {depth, camera, hand_eye, current}) opt->needs(rgb);
  for (CLI::Option* opt : {rgb, n_objects, seed}) {
    opt->excludes(box);
    opt->excludes(reference);
  }
  rgb->excludes(n_objects)->excludes(seed);
  cmd->add_flag("--json", o->box_opts.json, "Print JSON");
  cmd->callback([o, out] {
    if (o->box || o->box_opts.reference) {
      BoxDemoOpts b = o->box_opts;
      b.out_dir = out->count() > 0 ? o->out_dir : "";
      RunBoxDemoCommand(b);
      return;
    }
#ifndef GRASPKIT_HAS_NETS
    if (!o->rgb.empty()) throw UsageError("--rgb: this graspkit was built without the detector");
    BoxDemoOpts b = o->box_opts;  // without the detector only the box demo remains
    b.out_dir = out->count() > 0 ? o->out_dir : "";
    RunBoxDemoCommand(b);
#else
    if (!o->rgb.empty()) {
      RunImageDemo(*o);
      return;
    }
#ifdef GRASPKIT_HAS_SIM
    CellOpts cell;
    cell.robot = o->box_opts.robot;
    RunSimDemo(*o, cell);
#else
    BoxDemoOpts b = o->box_opts;  // without the simulator the box demo stands in
    b.out_dir = out->count() > 0 ? o->out_dir : "";
    RunBoxDemoCommand(b);
#endif
#endif
  });
}

}  // namespace graspkit::cli
