#include "graspkit/calibration/board.h"

#include <cmath>

#include <nlohmann/json.hpp>

#include "graspkit/config/strict_json.h"
#include "graspkit/core/error.h"

namespace graspkit::calibration {

void ChessboardSpec::Validate() const {
  GRASPKIT_CHECK_ARG(cols >= 2, "chessboard cols (inner corners along x) must be >= 2, got ", cols);
  GRASPKIT_CHECK_ARG(rows >= 2, "chessboard rows (inner corners along y) must be >= 2, got ", rows);
  GRASPKIT_CHECK_ARG(std::isfinite(square_m) && square_m > 0,
                     "chessboard square_m must be finite and > 0, got ", square_m);
}

std::vector<Eigen::Vector3d> BoardCornerPositions(const ChessboardSpec& board) {
  board.Validate();
  std::vector<Eigen::Vector3d> p_MK;
  p_MK.reserve(board.corner_count());
  for (int j = 0; j < board.rows; ++j) {
    for (int i = 0; i < board.cols; ++i) p_MK.emplace_back(i * board.square_m, j * board.square_m, 0.0);
  }
  return p_MK;
}

ChessboardSpec ChessboardFromJson(const nlohmann::json& j) {
  config::ObjectReader r(j, "chessboard");
  ChessboardSpec board;
  board.cols = r.Integer("cols");
  board.rows = r.Integer("rows");
  board.square_m = r.Number("square_m");
  r.Finish();
  try {
    board.Validate();
  } catch (const std::invalid_argument& e) {
    throw DataError(e.what());
  }
  return board;
}

nlohmann::json ChessboardToJson(const ChessboardSpec& board) {
  return {{"cols", board.cols}, {"rows", board.rows}, {"square_m", board.square_m}};
}

}  // namespace graspkit::calibration
