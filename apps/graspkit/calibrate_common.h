#pragma once
// What `calibrate intrinsics` and `calibrate hand-eye` share (cmd_calibrate.cpp): the board
// options, the images' folder, reading the images one by one, and the report pieces.
#include <filesystem>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "graspkit/calibration/board.h"
#include "graspkit/calibration/chessboard.h"

namespace graspkit::cli {

// --board COLSxROWS with --square-m, or --board-file (exactly one of the two).
struct BoardOpts {
  std::string board, board_file;
  double square_m = 0;
};
void AddBoardOptions(CLI::App* cmd, BoardOpts& o);
// @throws UsageError when neither is given; DataError for a bad board file.
calibration::ChessboardSpec BoardFrom(const BoardOpts& o);

// The folder named by --images. @throws DataError when it is not a folder.
void CheckImageFolder(const std::filesystem::path& dir);
// The .png/.jpg/.jpeg/.bmp/.tif/.tiff files of `dir` (any case), in sorted name order.
// @throws DataError when the folder holds none.
std::vector<std::filesystem::path> ListImages(const std::filesystem::path& dir);

// FindChessboards over the files `names` of `dir`, decoded one at a time (a folder of large
// images never sits in memory at once). A missing or corrupt file is rejected with the reason, the
// rest go on. `expected_size` as FindChessboards'.
calibration::BoardObservations FindChessboardsInFiles(const std::filesystem::path& dir,
                                                      const std::vector<std::string>& names,
                                                      const calibration::ChessboardSpec& board,
                                                      cv::Size expected_size = {});

nlohmann::json RejectedJson(const std::vector<calibration::RejectedView>& rejected);
void PrintRejected(const std::vector<calibration::RejectedView>& rejected);
// The warning for a board whose corner 0 cannot be told from the image (cols + rows even).
std::string SymmetricBoardWarning(const calibration::ChessboardSpec& board, bool hand_eye);

void RegisterCalibrateHandEye(CLI::App& calibrate);  // cmd_calibrate_hand_eye.cpp

}  // namespace graspkit::cli
