// graspkit sim torque / render: the MuJoCo work cell of SPEC §7-§8 (sim trials: cmd_sim_trials.cpp).
#include <chrono>
#include <cstdio>

#include "commands.h"
#include "graspkit/core/error.h"

#ifdef GRASPKIT_HAS_SIM
#include <opencv2/core.hpp>

#include "graspkit/config/json_config.h"
#include "graspkit/core/angles.h"
#include "graspkit/core/grasp_pose.h"
#include "graspkit/benchmarks/results_json.h"
#include "graspkit/sim/torque_experiment.h"
#include "graspkit/sim_bridge/render_look.h"
#endif

namespace graspkit::cli {

#ifdef GRASPKIT_HAS_SIM
namespace fs = std::filesystem;

void AddCellOptions(CLI::App* cmd, CellOpts& o) {
  cmd->add_option("--robot", o.robot, "Arm of the primitive scene, from its DH table: ur5 or ur5e")
      ->check(CLI::IsMember({"ur5", "ur5e"}));
  cmd->add_option(
      "--assets", o.assets,
      "Use the high-fidelity models (Menagerie UR5e + Robotiq 2F-85 + YCB objects) from this folder "
      "(shared/assets/mujoco)");
}

void AddObjectSetOptions(CLI::App* cmd, CellOpts& o, bool lab) {
  auto* set = cmd->add_option("--object-set", o.object_set, "Objects from this folder of object folders (model.xml each)")
                  ->needs(cmd->get_option("--assets"));
  cmd->add_option("--object-list", o.object_list, "Only the object folders this file names, one a line")->needs(set);
  if (lab) cmd->add_option("--object-density", o.density, "Density of the set's meshes, kg/m3 (default 400)")->check(FiniteRange(10, 5000));
}

sim::SceneParams SceneFrom(const CellOpts& o) {
  sim::SceneParams p;
  p.robot = RobotModel::FromName(o.robot);
  if (!o.assets.empty()) {
    std::error_code ec;
    if (!fs::is_directory(o.assets, ec)) throw DataError("--assets: no such folder: " + o.assets);
    p.fidelity = sim::SceneFidelity::kHighFidelity;
    p.asset_dir = o.assets;
  }
  if (o.object_set.empty()) return p;
  p.object_set = sim::LoadObjectSet({o.object_set, o.object_list, o.density});
  for (const sim::SkippedObject& s : p.object_set.skipped)
    std::fprintf(stderr, "graspkit: skipped object %s: %s\n", s.folder.c_str(), s.reason.c_str());
  return p;
}

namespace {

// Mz over time through gnuplot. gnuplot's own messages never reach our stdout (RunGnuplot), so
// `--plot F --json` still prints only JSON.
void PlotTorque(const fs::path& png, const sim::TorqueExperimentResult& r) {
  const sim::TorquePlot plot = sim::TorquePlotScript(r, "mz.dat", "plot.png");
  GnuplotJob job;
  job.script = plot.script;
  job.inputs = {{"mz.dat", plot.data}};
  job.outputs = {{"plot.png", png}};
  RunGnuplot(job);
}

void RegisterTorque(CLI::App& sim_cmd) {
  auto* cmd = sim_cmd.add_subcommand(
      "torque", "Paper Fig 14: the platform's Z torque when grasping a fixed object with an angle error");
  struct Opts {
    CellOpts cell;
    std::string object, csv, plot;
    std::vector<double> errors{0.0, 10.0};
    double yaw_deg = 20.0;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--object", o->object, "screwdriver, banana, hammer, wrench (paper), any built-in, or one of --object-set")
      ->required();
  cmd->add_option("--angle-error", o->errors,
                  "Angle errors added to the oracle's angle, degrees (comma list)")
      ->delimiter(',')
      ->check(Finite());
  cmd->add_option("--yaw", o->yaw_deg, "The object's yaw on the platform, degrees")->check(Finite());
  cmd->add_option("--csv", o->csv, "Write the sensor log (every physics step) as CSV");
  cmd->add_option("--plot", o->plot, "Plot Mz over time per angle error (PNG, needs gnuplot)");
  cmd->add_flag("--json", o->json, "Print JSON");
  AddCellOptions(cmd, o->cell);
  AddObjectSetOptions(cmd, o->cell, false);
  cmd->callback([o] {
    if (!o->csv.empty()) CheckOutputFile(o->csv);
    if (!o->plot.empty()) CheckOutputFile(o->plot);
    sim::TorqueExperimentParams p;
    p.object = o->object;
    p.angle_errors_deg = o->errors;
    p.yaw_rad = DegToRad(o->yaw_deg);
    p.scene = SceneFrom(o->cell);
    const sim::TorqueExperimentResult r = sim::RunTorqueExperiment(p);
    if (!o->csv.empty()) WriteTextFileAtomic(o->csv, sim::TorqueCsv(r));
    if (!o->plot.empty()) PlotTorque(o->plot, r);
    if (o->json) {
      PrintJson(sim::TorqueJson(r));
    } else {
      std::printf("%s", sim::FormatTorqueReport(r, sim::DescribeCell(p.scene)).c_str());
      if (!o->csv.empty()) std::printf("wrote %s\n", o->csv.c_str());
      if (!o->plot.empty()) std::printf("wrote %s\n", o->plot.c_str());
    }
    // The results are printed either way; without a single grip there is no torque to compare.
    if (const std::string why = r.NoGripMessage(); !why.empty()) throw DataError(why);
  });
}


void RegisterRender(CLI::App& sim_cmd) {
  auto* cmd = sim_cmd.add_subcommand("render", "Render the overhead camera's view of objects on the platform");
  struct Opts {
    CellOpts cell;
    std::string object, out, frames, trial_frames, background, spacing = "auto";
    double x = 0.0, y = 0.0, yaw_deg = 30.0, fps = 10.0;
    int columns = 3;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--object", o->object, "A built-in object, or NAME,NAME,... on a grid")->required();
  cmd->add_option("-o,--out", o->out, "The colour image (PNG)")->required();
  cmd->add_option("--columns", o->columns, "Several objects: a grid this many wide (1 to 16, default 3)")
      ->check(IntRange(1, 16));
  cmd->add_option("--spacing", o->spacing, "The grid's pitch \"dx dy\" in metres, or auto: side by side, 1 cm apart (default)");
  cmd->add_option("--x", o->x, "Where the object (the grid's middle) stands, x in metres")->check(Finite());
  cmd->add_option("--y", o->y, "... and y in metres (the grid's first row is one pitch further)")->check(Finite());
  cmd->add_option("--yaw", o->yaw_deg, "The objects' yaw, degrees (default 30)")->check(Finite());
  cmd->add_option("--frames", o->frames, "Also write a Cornell-style frame folder here (r.png, d.tiff, mask.png, ...)");
  cmd->add_option("--background", o->background, "Also render the empty cell here (PNG), for `detect --background`");
  cmd->add_option("--trial-frames", o->trial_frames, "Run the oracle's grasp and write its frames here (PNG)");
  cmd->add_option("--fps", o->fps, "Frame rate of --trial-frames (default 10)")->check(FiniteRange(0.5, 100.0));
  cmd->add_flag("--json", o->json, "Print JSON");
  AddCellOptions(cmd, o->cell);
  cmd->callback([o] {
    // Every output and the layout are checked before anything is rendered or written.
    sim::RenderLookParams p;
    CheckImageOutput("-o", o->out);
    CheckOutputFile(o->out);
    if (!o->background.empty()) {
      CheckImageOutput("--background", o->background);
      CheckOutputFile(o->background);
    }
    p.grid.columns = o->columns;
    p.grid.origin = {o->x, o->y, DegToRad(o->yaw_deg)};
    if (o->spacing != "auto") {
      const std::vector<double> pitch = ParseNumbers(o->spacing, "--spacing", 2, "\"dx dy\" (m)");
      for (double d : pitch) {
        if (!(d > 0 && d <= 1.0)) throw UsageError("--spacing: " + o->spacing + ": each pitch must be in (0, 1] m");
      }
      p.grid.pitch_m = Eigen::Vector2d(pitch[0], pitch[1]);
    }
    p.objects = sim::ObjectNamesFromSpec(o->object);
    try {
      sim::GridPlacements(p.objects, p.grid);
    } catch (const std::invalid_argument& e) {
      throw UsageError("--spacing: " + o->spacing + ": " + e.what());
    }
    p.scene = SceneFrom(o->cell);
    p.image = o->out;
    p.background = o->background;
    p.frames = o->frames;
    p.trial_frames = o->trial_frames;
    p.fps = o->fps;
    if (!o->frames.empty()) PrepareOutputFolder("--frames", o->frames);
    if (!o->trial_frames.empty()) PrepareOutputFolder("--trial-frames", o->trial_frames);
    const sim::RenderLookResult r = sim::RenderLook(p);
    if (o->json) {
      PrintJson({{"object", o->object},
                 {"written", r.written},
                 {"oracle_grasp", GraspToJson(r.oracle_grasp)},
                 {"render_wall_s", r.render_wall_s},
                 {"trial", r.trial_outcome.empty() ? nlohmann::json() : nlohmann::json(r.trial_outcome)}});
      return;
    }
    for (const std::string& w : r.written) std::printf("wrote %s\n", w.c_str());
  });
}

}  // namespace

void RegisterSim(CLI::App& app) {
  auto* cmd =
      app.add_subcommand("sim", "MuJoCo simulation: the paper's torque experiment and Table 2 grasp trials");
  cmd->require_subcommand(1);
  RegisterTorque(*cmd);
  RegisterSimTrials(*cmd);
  RegisterSimClutter(*cmd, Tier::kProduct);
  RegisterRender(*cmd);
  RegisterSimCalibration(*cmd);
}

#else

void RegisterSim(CLI::App& app) {
  auto* cmd = app.add_subcommand("sim", "MuJoCo simulation (not in this build)");
  cmd->allow_extras();
  cmd->callback(
      [] { throw DataError("this graspkit was built without MuJoCo (libmujoco-dev) and EGL: no sim"); });
}

void RegisterSimStudies(CLI::App& app) {
  const auto found = app.get_subcommands([](const CLI::App* s) { return s->get_name() == "sim"; });
  if (found.empty()) RegisterSim(app);  // the same "not in this build" error
}

#endif

}  // namespace graspkit::cli
