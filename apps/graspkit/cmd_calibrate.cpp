// graspkit calibrate intrinsics | hand-eye: the camera and where it sits, from chessboard images.
// This file: the board options (calibrate_common.h) and `calibrate intrinsics`.
#include <cstdio>

#include "calibrate_common.h"
#include "commands.h"
#include "graspkit/calibration/calibration_report.h"
#include "graspkit/config/json_config.h"

namespace graspkit::cli {
namespace fs = std::filesystem;
using namespace graspkit::calibration;

namespace {

CLI::Validator BoardSizeCheck() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        ChessboardSpec board;
        if (ParseBoardSize(text, board)) return {};
        return "must be COLSxROWS inner corners, both integers >= 2 (e.g. 9x6), got \"" + text + "\"";
      },
      "COLSxROWS", "BOARD");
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
    WriteTextFileAtomic(o->out, IntrinsicsToJson(c.K).dump(2) + "\n");
    if (board.symmetric())
      std::fprintf(stderr, "graspkit: warning: %s\n", SymmetricBoardWarning(board, false).c_str());
    if (o->json) {
      nlohmann::json j = IntrinsicsReportToJson(c, board, r.images);
      j["output"] = o->out;
      return PrintJson(j);
    }
    std::printf("%swrote %s\n", FormatIntrinsicsReport(c, board, r.images).c_str(), o->out.c_str());
  });
}

}  // namespace

void AddBoardOptions(CLI::App* cmd, BoardOpts& o) {
  auto* board =
      cmd->add_option("--board", o.board, "Chessboard inner corners COLSxROWS, e.g. 9x6 (needs --square-m)")
          ->check(BoardSizeCheck());
  auto* square =
      cmd->add_option("--square-m", o.square_m, "Side of one chessboard square, metres")->check(Positive());
  auto* file =
      cmd->add_option("--board-file", o.board_file,
                      "board.json {\"cols\", \"rows\", \"square_m\"} in place of --board and --square-m");
  board->needs(square);
  square->needs(board);
  file->excludes(board)->excludes(square);
}

ChessboardSpec BoardFrom(const BoardOpts& o) {
  if (!o.board_file.empty()) return FromFile(o.board_file, ChessboardFromJson);
  if (o.board.empty())
    throw UsageError("the board is required: --board COLSxROWS with --square-m, or --board-file");
  ChessboardSpec board;
  ParseBoardSize(o.board, board);
  board.square_m = o.square_m;
  return board;
}

void RegisterCalibrate(CLI::App& app) {
  auto* calibrate =
      app.add_subcommand("calibrate", "Camera intrinsics and hand-eye calibration from chessboard images");
  calibrate->require_subcommand(1);
  RegisterIntrinsics(*calibrate);
  RegisterCalibrateHandEye(*calibrate);
}

}  // namespace graspkit::cli
