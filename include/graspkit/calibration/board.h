#pragma once
/// @file
/// The calibration target: a printed chessboard, its frame M and the corners' positions in it.
///
/// Board frame M: the inner corner (i, j), i = 0..cols−1 along x_M, j = 0..rows−1 along y_M,
/// lies at p_M = (i·s, j·s, 0) with s the square side; corner index k = j·cols + i. z_M = x_M × y_M
/// points INTO the board (away from a camera that sees its printed face), so a camera facing the
/// board sees x_M to the right and y_M down, as in an image.
///
/// Colours: the board's squares form a (cols + 1) × (rows + 1) grid; square (a, b), a = 0..cols,
/// b = 0..rows, is black when a + b is even. Inner corner (i, j) is the lower-right corner of square
/// (i, j) (the one with the larger x_M and y_M), so square (0, 0), diagonally outside corner 0, is
/// black. When cols + rows is odd the board has no 180° symmetry and corner 0 is defined by the
/// colours alone (chessboard.h); a 9 × 6 board is such a board.

#include <vector>

#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>

namespace graspkit::calibration {

/// A chessboard of cols × rows INNER corners (OpenCV's patternSize), squares of side square_m.
struct ChessboardSpec {
  int cols = 0;         ///< Inner corners along x_M. @pre ≥ 2.
  int rows = 0;         ///< Inner corners along y_M. @pre ≥ 2.
  double square_m = 0;  ///< Side of one square, metres. @pre finite, > 0.

  /// @throws std::invalid_argument naming the first bad field.
  void Validate() const;

  int corner_count() const { return cols * rows; }
  /// True when cols + rows is even: the board looks the same turned by 180°, so which corner is
  /// corner 0 cannot be told from an image.
  bool symmetric() const { return (cols + rows) % 2 == 0; }
};

/// p_MK of every inner corner K, in board frame M, in corner-index order (k = j·cols + i).
/// @throws std::invalid_argument when the board is not valid.
std::vector<Eigen::Vector3d> BoardCornerPositions(const ChessboardSpec& board);

/// board.json: {"cols": 9, "rows": 6, "square_m": 0.025}, strict (unknown and missing keys are
/// errors naming them), validated.
/// @throws DataError naming the bad key or value.
ChessboardSpec ChessboardFromJson(const nlohmann::json& j);
nlohmann::json ChessboardToJson(const ChessboardSpec& board);

}  // namespace graspkit::calibration
