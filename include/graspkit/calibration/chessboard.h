#pragma once
/// @file
/// Finding the chessboard's inner corners in an image, sub-pixel, in the board's canonical order
/// (board.h), so that corner k of every view is the same physical corner (hand-eye needs it).

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "graspkit/calibration/board.h"

namespace graspkit::calibration {

/// What FindChessboard saw.
struct ChessboardDetection {
  bool found = false;
  /// The inner corners, pixels (column, row), in canonical order: corner k = j·cols + i is the
  /// board's corner (i, j) of board.h. Empty when not found.
  std::vector<cv::Point2f> corners;
  /// True when the board is symmetric (cols + rows even): the order is OpenCV's, and corner 0 may
  /// be either end of the board. Use an asymmetric board (9 × 6) for hand-eye calibration.
  bool orientation_ambiguous = false;
  /// Why the board was not found (empty when found).
  std::string reason;

  explicit operator bool() const { return found; }
};

/// Finds the board's inner corners: cv::findChessboardCorners (adaptive threshold, normalised
/// image; cv::findChessboardCornersSB when that fails), refined by cv::cornerSubPix, then put in
/// canonical order: (a) a mirrored order (the image-plane cross product of corner 1 − corner 0
/// and corner cols − corner 0 negative, image x right, y down) has each row reversed; (b) on an
/// asymmetric board, when the square diagonally outside corner 0 is not darker than the one
/// outside the last corner, the whole order is reversed.
/// @param image 8-bit grey or BGR (CV_8UC1, CV_8UC3, CV_8UC4).
/// @throws std::invalid_argument when the image is empty or of another type, or the board is
///   not valid.
ChessboardDetection FindChessboard(const cv::Mat& image, const ChessboardSpec& board);

/// FindChessboard's steps (a) and (b) on corners from any detector that returns them row by row
/// (cv::findChessboardCornersSB starts at the other end of an asymmetric board, for one): the
/// same corners in canonical order.
/// @param image the image they were found in (8-bit grey, BGR or BGRA), for the colour test.
/// @throws std::invalid_argument when the image is empty or of another type, the board is not
///   valid or `corners` does not hold board.corner_count() points.
std::vector<cv::Point2f> CanonicalCornerOrder(const cv::Mat& image, const ChessboardSpec& board,
                                              std::vector<cv::Point2f> corners);

/// One image of a set, by name (the file name, for reports).
struct NamedImage {
  std::string name;
  cv::Mat image;  ///< Empty for a file that could not be decoded (rejected as such).
};

/// A view left out of a calibration, and why.
struct RejectedView {
  std::string name;
  std::string reason;
};

/// Refuses a calibration with too few usable views: DataError "<what> needs at least
/// `min_views` views with the board found, got <found> of <total> (a.png: why; ...)", naming the
/// first five rejected views. Does nothing when found >= min_views.
void RequireViews(const std::string& what, size_t found, size_t total, const std::vector<RejectedView>& rejected,
                  int min_views = 3);

/// The board's corners in one view.
struct BoardObservation {
  std::string name;
  std::vector<cv::Point2f> corners;  ///< Canonical order, pixels.
};

/// FindChessboard over a set of images that must share one size.
struct BoardObservations {
  cv::Size image_size;  ///< The expected size when given, else the first decoded image's size.
  std::vector<BoardObservation> found;
  std::vector<RejectedView> rejected;  ///< In input order: empty image, size differs, board not found.
  bool orientation_ambiguous = false;  ///< The board is symmetric (ChessboardDetection).
};

/// Finds the board in every image. An empty image is rejected ("could not be decoded"), so is an
/// image whose size differs from `expected_size` (when not empty) or from the first decoded image.
/// @throws std::invalid_argument when the board is not valid.
BoardObservations FindChessboards(const std::vector<NamedImage>& images, const ChessboardSpec& board,
                                  cv::Size expected_size = {});

/// FindChessboards' step for one image, for a caller that decodes the images one at a time (so
/// that a folder of large images never sits in memory at once): appends the view to `seen.found`
/// or, with the reason, to `seen.rejected`. An empty `seen.image_size` takes this image's size.
/// @throws std::invalid_argument when the board is not valid.
void AddChessboardView(BoardObservations& seen, const NamedImage& view, const ChessboardSpec& board);

}  // namespace graspkit::calibration
