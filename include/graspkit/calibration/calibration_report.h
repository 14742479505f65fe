#pragma once
/// @file
/// What `graspkit calibrate intrinsics` and `calibrate hand-eye` do around the calibration itself:
/// the board size as written on a command line ("9x6"), a folder of calibration images read one
/// at a time, and the reports, as text and as JSON.

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>
#include <opencv2/core.hpp>

#include "graspkit/calibration/board.h"
#include "graspkit/calibration/chessboard.h"
#include "graspkit/calibration/hand_eye_views.h"
#include "graspkit/calibration/intrinsics_calibration.h"

namespace graspkit::calibration {

/// "9x6" → board.cols = 9, board.rows = 6 (square_m untouched); false, `board` untouched, unless
/// the text is two decimal integers in [2, 1000] around one 'x'.
bool ParseBoardSize(const std::string& text, ChessboardSpec& board);
/// The board `cols_x_rows` ("9x6", as ParseBoardSize reads it) with squares of `square_m`
/// (unchecked here: ChessboardSpec::Validate checks it).
/// @throws std::invalid_argument `must be COLSxROWS inner corners, both integers >= 2 (e.g. 9x6),
///   got "TEXT"`.
ChessboardSpec BoardFromSize(const std::string& cols_x_rows, double square_m);

/// @throws DataError `<what>: <dir> does not exist` or `... is not a folder`; `what` names the
///   folder's source (a command line passes its flag, "--images").
void CheckImageFolder(const std::filesystem::path& dir, const std::string& what);
/// The .png/.jpg/.jpeg/.bmp/.tif/.tiff files of `dir` (any case), in sorted name order.
/// @throws DataError as CheckImageFolder, or `<what>: no .png, ... images in <dir>`.
std::vector<std::filesystem::path> ListCalibrationImages(const std::filesystem::path& dir,
                                                         const std::string& what);

/// FindChessboards over the files `names` of `dir`, decoded one at a time (a folder of large
/// images never sits in memory at once). A missing or corrupt file is rejected with the reason,
/// the rest go on. `expected_size` as FindChessboards'.
/// @throws std::invalid_argument when the board is not valid.
BoardObservations FindChessboardsInFiles(const std::filesystem::path& dir,
                                         const std::vector<std::string>& names, const ChessboardSpec& board,
                                         cv::Size expected_size = {});

/// The warning for a board whose corner 0 cannot be told from the image (cols + rows even):
/// harmless for intrinsics, a hazard for hand-eye.
std::string SymmetricBoardWarning(const ChessboardSpec& board, bool hand_eye);

/// [{"image", "reason"}, ...].
nlohmann::json RejectedViewsToJson(const std::vector<RejectedView>& rejected);

/// `calibrate intrinsics`' report: `total` images given, the board, the RMS and per-view errors,
/// K and its distortion; text lines, or the JSON of `calibrate intrinsics --json` (less "output").
std::string FormatIntrinsicsReport(const IntrinsicsCalibration& c, const ChessboardSpec& board, size_t total);
nlohmann::json IntrinsicsReportToJson(const IntrinsicsCalibration& c, const ChessboardSpec& board,
                                      size_t total);

/// The names of the camera's and the board's transforms for a setup: X_BC and X_FM eye-to-hand,
/// X_FC and X_BM eye-in-hand.
std::string CameraTransformName(HandEyeSetup setup);
std::string BoardTransformName(HandEyeSetup setup);

/// `calibrate hand-eye`'s report of `r` from `total` views: the chosen transform, the residuals
/// per view, the five methods against the chosen one; text lines, or the JSON of
/// `calibrate hand-eye --json` (less "output").
std::string FormatHandEyeReport(const BoardViewsHandEye& r, size_t total);
nlohmann::json HandEyeReportToJson(const BoardViewsHandEye& r, size_t total);

/// `--distortion`'s names: "0" (none), "4", "5" or "8" (rational) coefficients.
/// @throws std::invalid_argument `distortion: expected 0, 4, 5 or 8 coefficients, got "<text>"`.
DistortionModel ParseDistortionModel(const std::string& coefficients);

/// `calibrate intrinsics` on a folder: the board found in each image of `dir`
/// (ListCalibrationImages; `what` names the folder's source), then CalibrateIntrinsics on the views
/// found, with the rejected ones in IntrinsicsCalibration::rejected.
struct FolderIntrinsics {
  IntrinsicsCalibration calibration;
  std::size_t images = 0;  ///< The images of the folder, found or not.
};
/// @throws DataError as ListCalibrationImages, RequireViews (fewer than 3 views) and
///   CalibrateIntrinsics; std::invalid_argument for a board that is not valid.
FolderIntrinsics CalibrateIntrinsicsFromFolder(const std::filesystem::path& dir, const std::string& what,
                                               const ChessboardSpec& board, const IntrinsicsParams& params);

/// `calibrate hand-eye` on a folder: the images that `poses` names in `dir` (CheckImageFolder;
/// `what` names its source) at K's size, then CalibrateHandEyeFromViews.
/// @throws as CheckImageFolder and CalibrateHandEyeFromViews.
BoardViewsHandEye CalibrateHandEyeFromFolder(const std::filesystem::path& dir, const std::string& what,
                                             const std::vector<RobotPoseView>& poses, const ChessboardSpec& board,
                                             const CameraIntrinsics& K, HandEyeSetup setup, HandEyeMethod method);

/// The file `calibrate hand-eye` writes: {"X_BC" | "X_FC" (CameraTransformName): 4×4} of the chosen
/// method's transform, as HandEyeFromJson reads it.
nlohmann::json HandEyeOutputJson(const BoardViewsHandEye& r, HandEyeSetup setup);

}  // namespace graspkit::calibration
