// graspkit sim calibration-views: the simulated arm holds a chessboard in front of the overhead
// camera; the views, the flange poses and the truth for `graspkit calibrate`; and the study
// `sim calibration-study` (RegisterSimStudies, for graspkit-lab). docs/calibration.md.
#include <cstdio>

#include "commands.h"
#include "graspkit/calibration_study/calibration_folder.h"
#include "graspkit/calibration_study/calibration_study.h"
#include "graspkit/sim/calibration_views.h"

namespace graspkit::cli {
namespace {

void AddRobotOption(CLI::App* cmd, sim::CellSpec& cell) {
  cmd->add_option("--robot", cell.robot, "Arm: ur5 (default) or ur5e")->check(CLI::IsMember({"ur5", "ur5e"}));
}

// Prints "\rWHAT d/n" on stderr after each step unless quiet.
sim::CalibrationProgress Progress(bool quiet, const char* what) {
  return [quiet, what](int done, int total) {
    if (quiet) return;
    std::fprintf(stderr, "\r%s %d/%d", what, done, total);
    if (done == total) std::fprintf(stderr, "\n");
  };
}

}  // namespace

void RegisterSimStudies(CLI::App& app) {
  const std::vector<CLI::App*> found = app.get_subcommands([](const CLI::App* s) { return s->get_name() == "sim"; });
  CLI::App* sim_cmd = found.empty() ? app.add_subcommand("sim", "Simulation studies") : found.front();
  sim_cmd->require_subcommand(1);
  RegisterSimClutter(*sim_cmd, Tier::kLab);
  auto* cmd = sim_cmd->add_subcommand(
      "calibration-study", "How closely calibration from simulated views finds the true camera and X_BC, by views and method");
  struct Opts {
    sim::CalibrationStudyParams p;  // --views, --seeds, --seed
    sim::CellSpec cell;
    bool json = false, quiet = false;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--views", o->p.view_counts, "View counts, comma-separated (default 5,10,15,25)")
      ->delimiter(',')
      ->check(IntRange(3, 500));
  cmd->add_option("--seeds", o->p.seeds, "View sets per count (default 5)")->check(IntRange(1, 100));
  cmd->add_option("--seed", o->p.first_seed, "First seed (default 1)")->check(Seed());
  cmd->add_flag("--json", o->json, "Print JSON");
  cmd->add_flag("-q,--quiet", o->quiet, "No progress on stderr");
  AddRobotOption(cmd, o->cell);
  cmd->callback([o] {
    const sim::CalibrationStudyParams& p = o->p;
    const auto rows = sim::RunCalibrationStudy(SceneFrom(o->cell), p, Progress(o->quiet, "calibrated seeds"));
    PrintReport(o->json,
                {{"seeds", p.seeds},
                 {"first_seed", p.first_seed},
                 {"robot", o->cell.robot},
                 {"rows", sim::CalibrationStudyJson(rows)}},
                sim::FormatCalibrationStudy(rows, o->cell.robot, p));
  });
}

void RegisterSimCalibration(CLI::App& sim_cmd) {
  auto* cmd = sim_cmd.add_subcommand(
      "calibration-views", "Render views of a chessboard held by the arm, with the flange poses and the truth, for `calibrate`");
  struct Opts {
    sim::CalibrationViewParams p;  // --n, --seed, --max-tilt
    sim::CellSpec cell;
    std::string out, setup = "eye-to-hand";
    bool json = false, quiet = false;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--n", o->p.views, "How many views (default 15)")->check(IntRange(1, 500));
  cmd->add_option("-o,--out", o->out, "Folder for view_NNN.png, poses.json, board.json and truth/")->required();
  cmd->add_option("--seed", o->p.seed, "Seed of the board poses (default 1)")->check(Seed());
  cmd->add_option("--setup", o->setup, "eye-to-hand: the camera fixed, the board in the gripper (the only one)")
      ->check(CLI::IsMember({"eye-to-hand"}));
  cmd->add_option("--max-tilt", o->p.max_tilt_deg,
                  "Largest board tilt from the camera's axis, degrees (default 35)")
      ->check(FiniteRange(0.0, 70.0));
  cmd->add_flag("--json", o->json, "Print JSON");
  cmd->add_flag("-q,--quiet", o->quiet, "No progress on stderr");
  AddRobotOption(cmd, o->cell);
  cmd->callback([o] {
    PrepareOutputFolder("-o", o->out);
    const sim::CalibrationViewSet set = sim::RenderCalibrationViews(
        SceneFrom(o->cell), o->p, Progress(o->quiet || o->json, "rendered views"));
    const auto written = sim::WriteCalibrationViewFolder(o->out, set);
    PrintReport(o->json, sim::CalibrationViewSetJson(set, written),
                sim::FormatCalibrationViewSet(set, o->out));
  });
}

}  // namespace graspkit::cli
