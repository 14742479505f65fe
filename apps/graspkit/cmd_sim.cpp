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
#include "graspkit/sim/grasp_source.h"
#include "graspkit/sim/layout.h"
#include "graspkit/sim/renderer.h"
#include "graspkit/sim/torque_experiment.h"
#include "graspkit/sim_bridge/frame_image.h"
#include "graspkit/benchmarks/results_json.h"
#include "graspkit/vision/draw.h"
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

sim::SceneParams SceneFrom(const CellOpts& o) {
  sim::SceneParams p;
  p.robot = RobotModel::FromName(o.robot);
  if (!o.assets.empty()) {
    std::error_code ec;
    if (!fs::is_directory(o.assets, ec)) throw DataError("--assets: no such folder: " + o.assets);
    p.fidelity = sim::SceneFidelity::kHighFidelity;
    p.asset_dir = o.assets;
  }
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
  cmd->add_option("--object", o->object,
                  "screwdriver, banana, hammer, wrench (paper), or any built-in object")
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
    if (!r.any_gripped() && r.first_failure() != nullptr) {
      const sim::TorqueRun* failed = r.first_failure();
      char angle[32];
      std::snprintf(angle, sizeof angle, "%g", failed->angle_error_deg);
      throw DataError("no run gripped the " + r.object + " (angle error " + angle +
                      " deg: " + sim::ToString(failed->outcome) +
                      (failed->message.empty() ? std::string() : ": " + failed->message) + ")");
    }
  });
}


void RegisterRender(CLI::App& sim_cmd) {
  auto* cmd =
      sim_cmd.add_subcommand("render", "Render the overhead RGB-D camera over one object, to look at");
  struct Opts {
    CellOpts cell;
    std::string object, out, frames, trial_frames, background;
    double x = 0.0, y = 0.0, yaw_deg = 30.0, fps = 10.0;
    std::string spacing = "auto";
    int columns = 3;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--object", o->object, "A built-in object (or NAME,NAME,... side by side)")->required();
  cmd->add_option("--columns", o->columns, "Several objects: a grid this many wide (1 to 16, default 3)")
      ->check(IntRange(1, 16));
  cmd->add_option("--spacing", o->spacing,
                  "The grid's pitch \"dx dy\" in metres, or auto: side by side, 1 cm apart (default auto)");
  cmd->add_option("-o,--out", o->out, "The colour image (PNG)")->required();
  cmd->add_option("--frames", o->frames,
                  "Also write the Cornell-style frame here: r.png, d.tiff (metres), mask.png (0 background, "
                  "k object k, 255 robot), camera.json, X_BC.json, grasp.json (the oracle's) and grasp.png");
  cmd->add_option("--trial-frames", o->trial_frames, "Run the oracle grasp and write its frames here (PNG)");
  cmd->add_option("--background", o->background,
                  "Also render the same cell without the objects here (PNG): the empty-scene image that "
                  "`detect --background` subtracts (SPEC §3)");
  cmd->add_option("--fps", o->fps, "Frame rate of --trial-frames")->check(FiniteRange(0.5, 100.0));
  cmd->add_option("--x", o->x, "Object position on the platform, x (m)")->check(Finite());
  cmd->add_option("--y", o->y, "Object position on the platform, y (m)")->check(Finite());
  cmd->add_option("--yaw", o->yaw_deg, "Object yaw, degrees")->check(Finite());
  cmd->add_flag("--json", o->json, "Print JSON");
  AddCellOptions(cmd, o->cell);
  cmd->callback([o] {
    // Every output is checked before anything is rendered or written (the folders are made
    // once the scene's options are known to be good).
    CheckImageOutput("-o", o->out);
    CheckOutputFile(o->out);
    if (!o->background.empty()) {
      CheckImageOutput("--background", o->background);
      CheckOutputFile(o->background);
    }
    sim::SceneParams p = SceneFrom(o->cell);
    std::vector<sim::ObjectModel> models;
    for (const std::string& name : sim::ObjectNamesFromSpec(o->object)) models.push_back(sim::BuiltinObject(name));
    sim::GridParams grid;
    grid.columns = o->columns;
    grid.origin = {o->x, o->y, DegToRad(o->yaw_deg)};
    if (o->spacing != "auto") {
      const std::vector<double> pitch = ParseNumbers(o->spacing, "--spacing", 2, "\"dx dy\" (m)");
      for (double d : pitch) {
        if (!(d > 0 && d <= 1.0)) throw UsageError("--spacing: " + o->spacing + ": each pitch must be in (0, 1] m");
      }
      grid.pitch_m = Eigen::Vector2d(pitch[0], pitch[1]);
    }
    std::vector<sim::PlanarPose> poses;
    try {
      poses = sim::GridLayout(models, grid);
    } catch (const std::invalid_argument& e) {
      throw UsageError("--spacing: " + o->spacing + ": " + e.what());
    }
    for (size_t i = 0; i < models.size(); ++i) {
      sim::ObjectPlacement pl;
      pl.model = models[i];
      pl.x_m = poses[i].x_m;
      pl.y_m = poses[i].y_m;
      pl.yaw_rad = poses[i].yaw_rad;
      p.objects.push_back(pl);
    }
    if (!o->frames.empty()) PrepareOutputFolder("--frames", o->frames);
    if (!o->trial_frames.empty()) PrepareOutputFolder("--trial-frames", o->trial_frames);
    sim::Scene scene(p);
    scene.Settle(0.3);
    sim::Renderer renderer(scene);
    const auto render0 = std::chrono::steady_clock::now();
    const sim::RenderedFrame f = renderer.Render(scene);
    const double render_wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - render0).count();
    const cv::Mat bgr = sim::BgrImageOf(f);
    WriteImageAtomic(o->out, bgr);
    const sim::GraspCandidate grasp = sim::OracleGrasp(scene, 0);
    std::vector<std::string> written{o->out};
    if (!o->background.empty()) {
      sim::SceneParams empty_params = p;
      empty_params.objects.clear();
      sim::Scene empty(empty_params);
      empty.Settle(0.3);
      sim::Renderer empty_renderer(empty);
      WriteImageAtomic(o->background, sim::BgrImageOf(empty_renderer.Render(empty)));
      written.push_back(o->background);
    }
    if (!o->frames.empty()) {
      for (const fs::path& w : sim::WriteFrameFolder(o->frames, f, scene.camera(), scene.X_BC(), grasp.grasp)) {
        written.push_back(w.string());
      }
    }
    std::string outcome;
    if (!o->trial_frames.empty()) {
      const fs::path dir(o->trial_frames);
      const GripperPose pose = GraspToBaseAtDepth(grasp.grasp, *grasp.depth_m, scene.camera(), scene.X_BC());
      int frame = 0;
      double next_t = 0.0;
      const sim::GraspTrialResult r = sim::RunGraspTrial(scene, 0, pose, {}, [&](sim::Scene& s, double t) {
        if (t + 1e-9 < next_t) return;
        next_t += 1.0 / o->fps;
        char name[32];
        std::snprintf(name, sizeof name, "frame_%04d.png", frame++);
        WriteImageAtomic(dir / name, sim::BgrImageOf(renderer.Render(s)));
      });
      outcome = sim::ToString(r.outcome);
      written.push_back((dir / "frame_*.png").string() + " (" + std::to_string(frame) + " frames, grasp " +
                        outcome + ")");
    }
    if (o->json) {
      PrintJson({{"object", o->object},
                 {"written", written},
                 {"oracle_grasp", GraspToJson(grasp.grasp)},
                 {"render_wall_s", render_wall_s},
                 {"trial", outcome.empty() ? nlohmann::json() : nlohmann::json(outcome)}});
      return;
    }
    for (const std::string& w : written) std::printf("wrote %s\n", w.c_str());
  });
}


}  // namespace

void RegisterSim(CLI::App& app) {
  auto* cmd =
      app.add_subcommand("sim", "MuJoCo simulation: the paper's torque experiment and Table 2 grasp trials");
  cmd->require_subcommand(1);
  RegisterTorque(*cmd);
  RegisterSimTrials(*cmd);
  RegisterSimClutter(*cmd);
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

#endif

}  // namespace graspkit::cli
