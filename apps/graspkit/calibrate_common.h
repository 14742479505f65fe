#pragma once
// What `calibrate intrinsics` and `calibrate hand-eye` share (cmd_calibrate.cpp): the board options.
#include <string>

#include "commands.h"
#include "graspkit/calibration/board.h"

namespace graspkit::cli {

// --board COLSxROWS with --square-m, or --board-file (exactly one of the two).
struct BoardOpts {
  std::string board, board_file;
  double square_m = 0;
};
void AddBoardOptions(CLI::App* cmd, BoardOpts& o);
// @throws UsageError when neither is given; DataError for a bad board file.
calibration::ChessboardSpec BoardFrom(const BoardOpts& o);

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

void RegisterCalibrateHandEye(CLI::App& calibrate);  // cmd_calibrate_hand_eye.cpp

}  // namespace graspkit::cli
