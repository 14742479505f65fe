// graspkit calibrate hand-eye: where the camera is relative to the robot (X_BC, or X_FC for a
// camera on the flange), from chessboard images and the flange pose at each.
#include <cstdio>

#include "calibrate_common.h"
#include "commands.h"
#include "graspkit/calibration/hand_eye_views.h"
#include "graspkit/calibration/robot_poses.h"
#include "graspkit/config/json_config.h"
#include "graspkit/core/angles.h"
#include "graspkit/core/rotation.h"

namespace graspkit::cli {
namespace {
namespace fs = std::filesystem;
using namespace graspkit::calibration;

// `parse(text)` as a CLI11 check: its std::invalid_argument message is the error.
template <typename Parse>
CLI::Validator NameCheck(Parse parse, const std::string& name) {
  return CLI::Validator(
      [parse](std::string& text) -> std::string {
        try {
          parse(text);
          return {};
        } catch (const std::invalid_argument& e) {
          return e.what();
        }
      },
      name, name);
}

// A file's typed reader with the file's name in its DataError.
template <typename F>
auto FromFile(const std::string& path, F read) -> decltype(read(nlohmann::json())) {
  const nlohmann::json j = ReadJsonFile(path);
  try {
    return read(j);
  } catch (const DataError& e) {
    throw DataError(path + ": " + e.what());
  }
}

struct Names {
  std::string camera, board;  // "X_BC", "X_FM" or "X_FC", "X_BM"
};
Names NamesFor(HandEyeSetup setup) {
  return setup == HandEyeSetup::kEyeToHand ? Names{"X_BC", "X_FM"} : Names{"X_FC", "X_BM"};
}

void PrintPose(const std::string& label, const Eigen::Isometry3d& X, const char* what) {
  const Eigen::Vector3d& p = X.translation();
  const Eigen::Vector3d rpy = RpyFromRotation(X.linear());
  std::printf("%-20s p %.5f %.5f %.5f m  rpy %.3f %.3f %.3f deg  (%s)\n", label.c_str(), p.x(), p.y(), p.z(),
              RadToDeg(rpy.x()), RadToDeg(rpy.y()), RadToDeg(rpy.z()), what);
}

void PrintText(const HandEyeComparison& cmp, const std::vector<BoardViewFit>& views,
               const std::vector<RejectedView>& rejected, size_t total, const std::string& out) {
  const HandEyeCalibration& c = cmp.chosen;
  const Names n = NamesFor(c.setup);
  std::printf("hand-eye (%s, %s) from %zu of %zu views\n", HandEyeSetupName(c.setup).c_str(),
              HandEyeMethodName(c.method).c_str(), views.size(), total);
  PrintRejected(rejected);
  const bool to_hand = c.setup == HandEyeSetup::kEyeToHand;
  std::printf("%s (camera in %s)\n", n.camera.c_str(), to_hand ? "base" : "flange");
  const Eigen::Matrix4d M = c.X_camera.matrix();
  for (int r = 0; r < 4; ++r)
    std::printf("  %10.6f %10.6f %10.6f %10.6f\n", M(r, 0), M(r, 1), M(r, 2), M(r, 3));
  PrintPose(n.camera, c.X_camera, to_hand ? "camera in base" : "camera in flange");
  PrintPose(n.board, c.X_board, to_hand ? "board in flange" : "board in base");
  const ResidualSummary& s = c.summary;
  std::printf(
      "residuals            median %.3f mm %.4f deg, max %.3f mm %.4f deg (board through the robot vs "
      "seen by the camera)\n",
      s.median_translation_mm, s.median_rotation_deg, s.max_translation_mm, s.max_rotation_deg);
  std::printf("per view             residual mm, deg; board fit px\n");
  for (size_t i = 0; i < views.size(); ++i) {
    std::printf("  %-30s %8.3f %8.4f %8.4f\n", views[i].image.c_str(), c.residuals[i].translation_mm,
                c.residuals[i].rotation_deg, views[i].pnp_rms_px);
  }
  std::printf("methods              %s from %s's; residual median\n", n.camera.c_str(),
              HandEyeMethodName(c.method).c_str());
  for (const HandEyeMethodResult& m : cmp.methods) {
    if (!m.ok) {
      std::printf("  %-11s failed: %s\n", HandEyeMethodName(m.method).c_str(), m.error.c_str());
      continue;
    }
    std::printf("  %-11s %8.3f mm %8.4f deg; %.3f mm %.4f deg%s\n", HandEyeMethodName(m.method).c_str(),
                m.from_chosen.translation_mm, m.from_chosen.rotation_deg,
                m.result.summary.median_translation_mm, m.result.summary.median_rotation_deg,
                m.method == c.method ? "  (chosen)" : "");
  }
  std::printf("spread across methods %.3f mm %.4f deg (largest difference from %s)\n",
              cmp.spread.translation_mm, cmp.spread.rotation_deg, HandEyeMethodName(c.method).c_str());
  std::printf("wrote %s\n", out.c_str());
}

nlohmann::json ReportJson(const HandEyeComparison& cmp, const std::vector<BoardViewFit>& views,
                          const std::vector<RejectedView>& rejected, size_t total, const std::string& out) {
  const HandEyeCalibration& c = cmp.chosen;
  const Names n = NamesFor(c.setup);
  const auto summary = [](const ResidualSummary& s) {
    return nlohmann::json{{"median_translation_mm", s.median_translation_mm},
                          {"max_translation_mm", s.max_translation_mm},
                          {"median_rotation_deg", s.median_rotation_deg},
                          {"max_rotation_deg", s.max_rotation_deg}};
  };
  nlohmann::json v = nlohmann::json::array();
  for (size_t i = 0; i < views.size(); ++i) {
    v.push_back({{"image", views[i].image},
                 {"translation_mm", c.residuals[i].translation_mm},
                 {"rotation_deg", c.residuals[i].rotation_deg},
                 {"pnp_rms_px", views[i].pnp_rms_px}});
  }
  nlohmann::json methods = nlohmann::json::array();
  for (const HandEyeMethodResult& m : cmp.methods) {
    nlohmann::json j = {{"method", HandEyeMethodName(m.method)}, {"ok", m.ok}};
    if (!m.ok) j["error"] = m.error;
    if (m.ok) {
      j[n.camera] = TransformToJson(m.result.X_camera);
      j["from_chosen"] = {{"translation_mm", m.from_chosen.translation_mm},
                          {"rotation_deg", m.from_chosen.rotation_deg}};
      j["residuals"] = summary(m.result.summary);
    }
    methods.push_back(std::move(j));
  }
  return {
      {"setup", HandEyeSetupName(c.setup)},
      {"method", HandEyeMethodName(c.method)},
      {n.camera, TransformToJson(c.X_camera)},
      {n.board, TransformToJson(c.X_board)},
      {"residuals", summary(c.summary)},
      {"views", v},
      {"images", total},
      {"rejected", RejectedJson(rejected)},
      {"methods", methods},
      {"spread", {{"translation_mm", cmp.spread.translation_mm}, {"rotation_deg", cmp.spread.rotation_deg}}},
      {"output", out}};
}

}  // namespace

void RegisterCalibrateHandEye(CLI::App& calibrate) {
  auto* cmd = calibrate.add_subcommand(
      "hand-eye",
      "Where the camera is relative to the robot, from chessboard images and the flange pose at each");
  struct Opts {
    BoardOpts board;
    std::string images, poses, camera, out, setup = "eye-to-hand", method = "park", robot;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--images", o->images, "Folder of the images that --robot-poses names")->required();
  cmd->add_option(
         "--robot-poses", o->poses,
         "poses.json: the flange pose (position_m + rotation_vector_rad or a quaternion) and/or joints_rad "
         "of each view")
      ->required();
  AddBoardOptions(cmd, o->board);
  cmd->add_option("--camera", o->camera, "Intrinsics JSON of the camera (calibrate intrinsics' camera.json)")
      ->required();
  cmd->add_option("-o,--out", o->out, "Write X_BC (eye-to-hand) or X_FC (eye-in-hand) here as a 4x4")
      ->required();
  cmd->add_option("--setup", o->setup,
                  "eye-to-hand (default: the camera fixed above the table, the board held by the flange) or "
                  "eye-in-hand (the camera on the flange, the board fixed)")
      ->check(NameCheck(ParseHandEyeSetup, "SETUP"));
  cmd->add_option(
         "--method", o->method,
         "tsai | park | horaud | andreff | daniilidis. Default park (Park-Martin 1994): a least-squares fit "
         "of the rotations of every pair of views on the rotation group, steady under noise; all five "
         "are run and compared in the report")
      ->check(NameCheck(ParseHandEyeMethod, "METHOD"));
  cmd->add_option("--robot", o->robot,
                  "ur5 or ur5e: the arm whose forward kinematics turn joints_rad into flange "
                  "poses (overrides poses.json's \"robot\")")
      ->check(CLI::IsMember({"ur5", "ur5e"}));
  cmd->add_flag("--json", o->json, "Print JSON");
  cmd->callback([o] {
    CheckOutputFile(o->out);
    const HandEyeSetup setup = ParseHandEyeSetup(o->setup);
    const HandEyeMethod method = ParseHandEyeMethod(o->method);
    const ChessboardSpec board = BoardFrom(o->board);
    const CameraIntrinsics K = FromFile(o->camera, IntrinsicsFromJson);
    const std::optional<std::string> robot =
        o->robot.empty() ? std::nullopt : std::optional<std::string>(o->robot);
    const std::vector<RobotPoseView> poses =
        FromFile(o->poses, [&](const nlohmann::json& j) { return RobotPosesFromJson(j, robot); });
    CheckImageFolder(o->images);
    std::vector<std::string> names;
    for (const RobotPoseView& p : poses) names.push_back(p.image);
    const BoardObservations seen =
        FindChessboardsInFiles(o->images, names, board, cv::Size(K.width, K.height));
    const BoardViewsHandEye r = CalibrateHandEyeFromViews(seen, poses, board, K, setup, method);
    const HandEyeComparison& cmp = r.comparison;
    const Names n = NamesFor(setup);
    const nlohmann::json written = {{n.camera, TransformToJson(cmp.chosen.X_camera)}};
    WriteTextFileAtomic(o->out, written.dump(2) + "\n");
    if (board.symmetric())
      std::fprintf(stderr, "graspkit: warning: %s\n", SymmetricBoardWarning(board, true).c_str());
    if (o->json) {
      PrintJson(ReportJson(cmp, r.views, r.rejected, names.size(), o->out));
    } else {
      PrintText(cmp, r.views, r.rejected, names.size(), o->out);
    }
  });
}

}  // namespace graspkit::cli
