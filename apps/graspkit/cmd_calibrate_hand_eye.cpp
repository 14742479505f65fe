// graspkit calibrate hand-eye: where the camera is relative to the robot (X_BC, or X_FC for a
// camera on the flange), from chessboard images and the flange pose at each.
#include <cstdio>

#include "calibrate_common.h"
#include "commands.h"
#include "graspkit/calibration/calibration_report.h"
#include "graspkit/calibration/robot_poses.h"
#include "graspkit/config/json_config.h"

namespace graspkit::cli {
namespace {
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
  cmd->add_option("--robot-poses", o->poses,
                  "poses.json: each view's flange pose (position_m + rotation_vector_rad or a quaternion) "
                  "and/or joints_rad")
      ->required();
  AddBoardOptions(cmd, o->board);
  cmd->add_option("--camera", o->camera, "The camera's intrinsics (calibrate intrinsics' camera.json)")
      ->required();
  cmd->add_option("-o,--out", o->out, "Write X_BC (eye-to-hand) or X_FC (eye-in-hand) here as a 4x4")
      ->required();
  cmd->add_option("--setup", o->setup,
                  "eye-to-hand (the default: camera fixed above the table, board held by the flange) or "
                  "eye-in-hand (camera on the flange, board fixed)")
      ->check(NameCheck(ParseHandEyeSetup, "SETUP"));
  cmd->add_option("--method", o->method,
                  "tsai, park (the default: Park-Martin 1994, steady under noise), horaud, andreff or "
                  "daniilidis; all five are run and compared in the report")
      ->check(NameCheck(ParseHandEyeMethod, "METHOD"));
  cmd->add_option("--robot", o->robot,
                  "ur5 or ur5e: turns joints_rad into flange poses (over poses.json's \"robot\")")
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
    const BoardViewsHandEye r = CalibrateHandEyeFromFolder(o->images, "--images", poses, board, K, setup, method);
    WriteTextFileAtomic(o->out, HandEyeOutputJson(r, setup).dump(2) + "\n");
    if (board.symmetric())
      std::fprintf(stderr, "graspkit: warning: %s\n", SymmetricBoardWarning(board, true).c_str());
    if (o->json) {
      nlohmann::json j = HandEyeReportToJson(r, poses.size());
      j["output"] = o->out;
      return PrintJson(j);
    }
    std::printf("%swrote %s\n", FormatHandEyeReport(r, poses.size()).c_str(), o->out.c_str());
  });
}

}  // namespace graspkit::cli
