// graspkit sim torque / render: the MuJoCo work cell of SPEC §7-§8 (sim trials: cmd_sim_trials.cpp).
#include <cstdio>

#include "commands.h"
#include "graspkit/benchmarks/results_json.h"
#include "graspkit/core/angles.h"
#include "graspkit/sim/torque_experiment.h"
#include "graspkit/sim_bridge/render_look.h"

namespace graspkit::cli {
namespace fs = std::filesystem;

void AddCellOptions(CLI::App* cmd, sim::CellSpec& o) {
  cmd->add_option("--robot", o.robot, "Arm of the primitive scene, from its DH table: ur5 or ur5e")
      ->check(CLI::IsMember({"ur5", "ur5e"}));
  cmd->add_option(
      "--assets", o.assets,
      "Use the high-fidelity models (Menagerie UR5e + Robotiq 2F-85 + YCB objects) from this folder "
      "(shared/assets/mujoco)");
}

void AddObjectSetOptions(CLI::App* cmd, sim::CellSpec& o, bool lab) {
  auto* set = cmd->add_option("--object-set", o.object_set.dir,
                              "Objects from this folder of object folders (model.xml each)")
                  ->needs(cmd->get_option("--assets"));
  cmd->add_option("--object-list", o.object_set.list_file,
                  "Only the object folders this file names, one a line")
      ->needs(set);
  if (lab) {
    cmd->add_option("--object-density", o.object_set.density_kg_m3,
                    "Density of the set's meshes, kg/m3 (default 400)")
        ->check(FiniteRange(10, 5000));
  }
}

sim::SceneParams SceneFrom(const sim::CellSpec& o) {
  std::error_code ec;
  if (!o.assets.empty() && !fs::is_directory(o.assets, ec))
    throw DataError("--assets: no such folder: " + o.assets.string());
  sim::SceneParams p = sim::CellSceneParams(o);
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
    sim::TorqueExperimentParams p;  // --object, --angle-error
    sim::CellSpec cell;
    std::string csv, plot;
    double yaw_deg = 20.0;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--object", o->p.object,
                  "screwdriver, banana, hammer, wrench (paper), any built-in, or one of --object-set")
      ->required();
  cmd->add_option("--angle-error", o->p.angle_errors_deg,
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
    sim::TorqueExperimentParams& p = o->p;
    p.yaw_rad = DegToRad(o->yaw_deg);
    p.scene = SceneFrom(o->cell);
    const sim::TorqueExperimentResult r = sim::RunTorqueExperiment(p);
    if (!o->csv.empty()) WriteFileAtomic(o->csv, sim::TorqueCsv(r));
    if (!o->plot.empty()) PlotTorque(o->plot, r);
    PrintReport(o->json, sim::TorqueJson(r),
                sim::FormatTorqueReport(r, sim::DescribeCell(p.scene)) + WroteLines({o->csv, o->plot}));
    // The results are printed either way; without a single grip there is no torque to compare.
    if (const std::string why = r.NoGripMessage(); !why.empty()) throw DataError(why);
  });
}

void RegisterRender(CLI::App& sim_cmd) {
  auto* cmd = sim_cmd.add_subcommand("render", "Render the overhead camera's view of objects on the platform");
  struct Opts {
    sim::RenderLookParams p;  // -o, --columns, --x, --y, --frames, --background, --trial-frames, --fps
    sim::CellSpec cell;
    std::string object, spacing = "auto";
    double yaw_deg = 30.0;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  sim::RenderLookParams& p = o->p;
  cmd->add_option("--object", o->object, "A built-in object, or NAME,NAME,... on a grid")->required();
  cmd->add_option("-o,--out", p.image, "The colour image (PNG)")->required();
  cmd->add_option("--columns", p.grid.columns, "Several objects: a grid this many wide (1 to 16, default 3)")
      ->check(IntRange(1, 16));
  cmd->add_option("--spacing", o->spacing, "The grid's pitch \"dx dy\" in metres, or auto: side by side, 1 cm apart (default)");
  cmd->add_option("--x", p.grid.origin.x_m, "Where the object (the grid's middle) stands, x in metres")
      ->check(Finite());
  cmd->add_option("--y", p.grid.origin.y_m, "... and y in metres (the grid's first row is one pitch further)")
      ->check(Finite());
  cmd->add_option("--yaw", o->yaw_deg, "The objects' yaw, degrees (default 30)")->check(Finite());
  cmd->add_option("--frames", p.frames,
                  "Also write a Cornell-style frame folder here (r.png, d.tiff, mask.png, ...)");
  cmd->add_option("--background", p.background,
                  "Also render the empty cell here (PNG), for `detect --background`");
  cmd->add_option("--trial-frames", p.trial_frames, "Run the oracle's grasp and write its frames here (PNG)");
  cmd->add_option("--fps", p.fps, "Frame rate of --trial-frames (default 10)")
      ->check(FiniteRange(0.5, 100.0));
  cmd->add_flag("--json", o->json, "Print JSON");
  AddCellOptions(cmd, o->cell);
  cmd->callback([o] {
    // Every output and the layout are checked before anything is rendered or written.
    sim::RenderLookParams& p = o->p;
    CheckImageOutput("-o", p.image);
    if (!p.background.empty()) CheckImageOutput("--background", p.background);
    p.grid.origin.yaw_rad = DegToRad(o->yaw_deg);
    if (o->spacing != "auto") {
      const std::vector<double> pitch = ParseNumbers(o->spacing, "--spacing", 2, "\"dx dy\" (m)");
      for (double d : pitch) {
        if (!(d > 0 && d <= 1.0)) throw UsageError("--spacing: " + o->spacing + ": each pitch must be in (0, 1] m");
      }
      p.grid.pitch_m = Eigen::Vector2d(pitch[0], pitch[1]);
    }
    p.objects = sim::ObjectNamesFromSpec(o->object);
    ForFlag("--spacing: " + o->spacing, [&] { sim::GridPlacements(p.objects, p.grid); });
    p.scene = SceneFrom(o->cell);
    if (!p.frames.empty()) PrepareOutputFolder("--frames", p.frames);
    if (!p.trial_frames.empty()) PrepareOutputFolder("--trial-frames", p.trial_frames);
    const sim::RenderLookResult r = sim::RenderLook(p);
    nlohmann::json j = sim::RenderLookJson(r);
    j["object"] = o->object;
    PrintReport(o->json, j, WroteLines(r.written));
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

}  // namespace graspkit::cli
