// graspkit calibrate intrinsics | hand-eye: the camera and where it sits (X_BC, or X_FC for a
// camera on the flange), from chessboard images and, for hand-eye, the flange pose at each.
#include <optional>

#include "commands.h"
#include "graspkit/calibration/board.h"
#include "graspkit/calibration/calibration_report.h"
#include "graspkit/calibration/robot_poses.h"
#include "graspkit/config/json_config.h"

namespace graspkit::cli {
namespace {
using namespace graspkit::calibration;

// --board COLSxROWS with --square-m, or --board-file (exactly one of the two).
struct BoardOpts {
  std::string board, board_file;
  double square_m = 0;
};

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

void AddBoardOptions(CLI::App* cmd, BoardOpts& o) {
  auto* board =
      cmd->add_option("--board", o.board, "Chessboard inner corners COLSxROWS, e.g. 9x6 (needs --square-m)")
          ->check(ParsedBy([](const std::string& size) { return BoardFromSize(size, 0); }, "BOARD",
                           "COLSxROWS"));
  auto* square =
      cmd->add_option("--square-m", o.square_m, "Side of one chessboard square, metres")->check(Positive());
  auto* file =
      cmd->add_option("--board-file", o.board_file,
                      "board.json {\"cols\", \"rows\", \"square_m\"} in place of --board and --square-m");
  board->needs(square);
  square->needs(board);
  file->excludes(board)->excludes(square);
}

// @throws UsageError when neither is given; DataError for a bad board file.
ChessboardSpec BoardFrom(const BoardOpts& o) {
  if (!o.board_file.empty()) return FromFile(o.board_file, ChessboardFromJson);
  if (o.board.empty())
    throw UsageError("the board is required: --board COLSxROWS with --square-m, or --board-file");
  return BoardFromSize(o.board, o.square_m);
}

void RegisterIntrinsics(CLI::App& calibrate) {
  auto* cmd =
      calibrate.add_subcommand("intrinsics", "Camera intrinsics and lens distortion from chessboard images");
  struct Opts {
    BoardOpts board;
    std::string images, out, distortion = "5";
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--images", o->images,
                  "Folder of chessboard images (.png .jpg .jpeg .bmp .tif .tiff, name order)")
      ->required();
  AddBoardOptions(cmd, o->board);
  cmd->add_option("-o,--out", o->out, "Write the intrinsics here (camera.json)")->required();
  cmd->add_option(
         "--distortion", o->distortion,
         "Distortion coefficients: 5 (k1 k2 p1 p2 k3, the default), 4 (k3 = 0), 8 (rational) or 0 (none)")
      ->check(CLI::IsMember({"0", "4", "5", "8"}));
  cmd->add_flag("--json", o->json, "Print JSON");
  cmd->callback([o] {
    CheckOutputFile(o->out);
    const ChessboardSpec board = BoardFrom(o->board);
    IntrinsicsParams params;
    params.distortion = ParseDistortionModel(o->distortion);
    const FolderIntrinsics r = CalibrateIntrinsicsFromFolder(o->images, "--images", board, params);
    const IntrinsicsCalibration& c = r.calibration;
    WriteFileAtomic(o->out, IntrinsicsToJson(c.K).dump(2) + "\n");
    if (board.symmetric()) PrintWarnings({SymmetricBoardWarning(board, false)});
    nlohmann::json j = IntrinsicsReportToJson(c, board, r.images);
    j["output"] = o->out;
    PrintReport(o->json, j, FormatIntrinsicsReport(c, board, r.images) + "wrote " + o->out + "\n");
  });
}

void RegisterHandEye(CLI::App& calibrate) {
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
      ->check(ParsedBy(ParseHandEyeSetup, "SETUP"));
  cmd->add_option("--method", o->method,
                  "tsai, park (the default: Park-Martin 1994, steady under noise), horaud, andreff or "
                  "daniilidis; all five are run and compared in the report")
      ->check(ParsedBy(ParseHandEyeMethod, "METHOD"));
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
    const BoardViewsHandEye r =
        CalibrateHandEyeFromFolder(o->images, "--images", poses, board, K, setup, method);
    WriteFileAtomic(o->out, HandEyeOutputJson(r, setup).dump(2) + "\n");
    if (board.symmetric()) PrintWarnings({SymmetricBoardWarning(board, true)});
    nlohmann::json j = HandEyeReportToJson(r, poses.size());
    j["output"] = o->out;
    PrintReport(o->json, j, FormatHandEyeReport(r, poses.size()) + "wrote " + o->out + "\n");
  });
}

}  // namespace

void RegisterCalibrate(CLI::App& app) {
  auto* calibrate =
      app.add_subcommand("calibrate", "Camera intrinsics and hand-eye calibration from chessboard images");
  calibrate->require_subcommand(1);
  RegisterIntrinsics(*calibrate);
  RegisterHandEye(*calibrate);
}

}  // namespace graspkit::cli
