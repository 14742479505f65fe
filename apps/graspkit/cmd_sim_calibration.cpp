// graspkit sim calibration-views: the simulated arm holds a chessboard in front of the overhead
// camera; the views, the flange poses and the truth for `graspkit calibrate` (docs/calibration.md).
#include <cstdio>

#include "commands.h"
#include "graspkit/calibration/board.h"
#include "graspkit/config/json_config.h"
#include "graspkit/sim/calibration_views.h"
#include "graspkit/calibration_study/calibration_folder.h"
#include "graspkit/calibration_study/calibration_study.h"

namespace graspkit::cli {
namespace {

void RegisterStudy(CLI::App& sim_cmd) {
  auto* cmd = sim_cmd.add_subcommand(
      "calibration-study",
      "How closely calibration from simulated views recovers the true camera and X_BC, against the number "
      "of views and the hand-eye method (the table of docs/calibration.md)");
  struct Opts {
    CellOpts cell;
    std::vector<int> views{5, 10, 15, 25};
    int seeds = 5;
    unsigned long long seed = 1;
    bool json = false, quiet = false;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--views", o->views, "View counts, comma-separated (each the first N of one seed's views)")
      ->delimiter(',')
      ->check(IntRange(3, 500));
  cmd->add_option("--seeds", o->seeds, "Independent view sets per count")->check(IntRange(1, 100));
  cmd->add_option("--seed", o->seed, "First seed")->check(Seed());
  cmd->add_flag("--json", o->json, "Print JSON");
  cmd->add_flag("-q,--quiet", o->quiet, "No progress on stderr");
  cmd->add_option("--robot", o->cell.robot, "Arm of the primitive scene, from its DH table: ur5 or ur5e")
      ->check(CLI::IsMember({"ur5", "ur5e"}));
  cmd->callback([o] {
    sim::CalibrationStudyParams params;
    params.view_counts = o->views;
    params.seeds = o->seeds;
    params.first_seed = o->seed;
    const bool progress = !o->quiet;
    const std::vector<sim::CalibrationStudyRow> rows =
        sim::RunCalibrationStudy(SceneFrom(o->cell), params, [progress](int done, int total) {
          if (progress) std::fprintf(stderr, "\rcalibrated %d/%d seeds", done, total);
          if (progress && done == total) std::fprintf(stderr, "\n");
        });
    if (o->json) {
      nlohmann::json j = nlohmann::json::array();
      for (const auto& r : rows) {
        j.push_back({{"views", r.views},
                     {"method", r.method},
                     {"runs", r.runs},
                     {"failures", r.failures},
                     {"median_translation_mm", r.median_translation_mm},
                     {"max_translation_mm", r.max_translation_mm},
                     {"median_rotation_deg", r.median_rotation_deg},
                     {"max_rotation_deg", r.max_rotation_deg},
                     {"max_fx_error_pct", r.max_fx_error_pct},
                     {"max_fy_error_pct", r.max_fy_error_pct},
                     {"max_principal_point_error_px", r.max_principal_point_error_px},
                     {"median_rms_px", r.median_rms_px}});
      }
      PrintJson({{"seeds", o->seeds}, {"first_seed", o->seed}, {"robot", o->cell.robot}, {"rows", j}});
      return;
    }
    std::printf("eye-to-hand, %s, %d seeds from %llu; X_BC error against the truth (median / max over the seeds)\n",
                o->cell.robot.c_str(), o->seeds, o->seed);
    std::printf("| views | method     | runs | X_BC mm (med / max) | X_BC deg (med / max) | fx, fy max err %% | pp max px | rms px |\n");
    std::printf("|------:|------------|-----:|--------------------:|---------------------:|-----------------:|----------:|-------:|\n");
    for (const auto& r : rows) {
      std::printf("| %5d | %-10s | %4d | %8.3f / %8.3f | %8.4f / %8.4f | %6.3f, %6.3f | %9.2f | %6.3f |\n", r.views,
                  r.method.c_str(), r.runs, r.median_translation_mm, r.max_translation_mm, r.median_rotation_deg,
                  r.max_rotation_deg, r.max_fx_error_pct, r.max_fy_error_pct, r.max_principal_point_error_px,
                  r.median_rms_px);
      for (const std::string& f : r.failures) std::printf("        failed: %s\n", f.c_str());
    }
  });
}

}  // namespace

void RegisterSimCalibration(CLI::App& sim_cmd) {
  RegisterStudy(sim_cmd);
  auto* cmd = sim_cmd.add_subcommand(
      "calibration-views",
      "Render N views of a chessboard held by the arm in front of the fixed camera, with the flange poses "
      "and the true camera and hand-eye transform, for `graspkit calibrate`");
  struct Opts {
    CellOpts cell;
    std::string out, setup = "eye-to-hand";
    int n = 15;
    unsigned long long seed = 1;
    double max_tilt_deg = 35.0;
    bool json = false, quiet = false;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--n", o->n, "Number of views")->check(IntRange(1, 500));
  cmd->add_option("-o,--out", o->out,
                  "Folder: view_NNN.png, poses.json, board.json, truth/camera.json, truth/X_BC.json, "
                  "truth/X_FM.json")
      ->required();
  cmd->add_option("--seed", o->seed, "Seed of the board poses")->check(Seed());
  cmd->add_option("--setup", o->setup,
                  "eye-to-hand: the camera fixed above the table, the board in the gripper (the paper's)")
      ->check(CLI::IsMember({"eye-to-hand"}));
  cmd->add_option("--max-tilt", o->max_tilt_deg, "Largest tilt of the board from the camera's axis, degrees")
      ->check(FiniteRange(0.0, 70.0));
  cmd->add_flag("--json", o->json, "Print JSON");
  cmd->add_flag("-q,--quiet", o->quiet, "No progress on stderr");
  cmd->add_option("--robot", o->cell.robot, "Arm of the primitive scene, from its DH table: ur5 or ur5e")
      ->check(CLI::IsMember({"ur5", "ur5e"}));
  cmd->callback([o] {
    PrepareOutputFolder("-o", o->out);
    sim::CalibrationViewParams params;
    params.views = o->n;
    params.seed = o->seed;
    params.max_tilt_deg = o->max_tilt_deg;
    const bool progress = !o->quiet && !o->json;
    const sim::CalibrationViewSet set =
        sim::RenderCalibrationViews(SceneFrom(o->cell), params, [progress](int done, int total) {
          if (progress) std::fprintf(stderr, "\rrendered %d/%d views", done, total);
          if (progress && done == total) std::fprintf(stderr, "\n");
        });
    const std::vector<std::filesystem::path> written = sim::WriteCalibrationViewFolder(o->out, set);
    if (o->json) {
      std::vector<std::string> files;
      for (const auto& w : written) files.push_back(w.string());
      PrintJson({{"views", set.views.size()},
                 {"draws", set.draws},
                 {"robot", set.robot},
                 {"board", calibration::ChessboardToJson({set.board.cols, set.board.rows, set.board.square_m})},
                 {"camera", IntrinsicsToJson(set.camera)},
                 {"X_BC", TransformToJson(set.X_BC)},
                 {"written", files}});
      return;
    }
    std::printf("%zu views of a %dx%d chessboard (%.0f mm squares) held by the %s, %d board poses drawn\n",
                set.views.size(), set.board.cols, set.board.rows, 1000 * set.board.square_m, set.robot.c_str(),
                set.draws);
    std::printf("wrote %s: view_000.png .. view_%03zu.png, poses.json, board.json, truth/{camera,X_BC,X_FM}.json\n",
                o->out.c_str(), set.views.size() - 1);
  });
}

}  // namespace graspkit::cli
