#include "graspkit/calibration/chessboard.h"

#include <algorithm>
#include <cmath>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include "graspkit/core/error.h"

namespace graspkit::calibration {

void RequireViews(const std::string& what, size_t found, size_t total, const std::vector<RejectedView>& rejected,
                  int min_views) {
  if (found >= static_cast<size_t>(min_views)) return;
  constexpr size_t kNamed = 5;
  std::string list;
  for (size_t i = 0; i < rejected.size() && i < kNamed; ++i) {
    list += (i ? "; " : "") + rejected[i].name + ": " + rejected[i].reason;
  }
  if (rejected.size() > kNamed) list += "; and " + std::to_string(rejected.size() - kNamed) + " more";
  throw DataError(internal::Concat(what, " needs at least ", min_views, " views with the board found, got ", found,
                                   " of ", total, list.empty() ? "" : " (" + list + ")"));
}

namespace {

cv::Mat ToGrey(const cv::Mat& image) {
  GRASPKIT_CHECK_ARG(!image.empty(), "chessboard image is empty");
  GRASPKIT_CHECK_ARG(image.type() == CV_8UC1 || image.type() == CV_8UC3 || image.type() == CV_8UC4,
                     "chessboard image must be 8-bit grey, BGR or BGRA, got ", image.channels(),
                     " channel(s) of OpenCV depth ", image.depth());
  if (image.type() == CV_8UC1) return image;
  cv::Mat grey;
  cv::cvtColor(image, grey, image.channels() == 3 ? cv::COLOR_BGR2GRAY : cv::COLOR_BGRA2GRAY);
  return grey;
}

// The smallest distance between neighbouring corners, pixels.
double MinSpacing(const std::vector<cv::Point2f>& c, int cols, int rows) {
  double d = 1e30;
  for (int j = 0; j < rows; ++j) {
    for (int i = 0; i < cols; ++i) {
      const cv::Point2f& p = c[j * cols + i];
      if (i + 1 < cols) d = std::min(d, cv::norm(c[j * cols + i + 1] - p));
      if (j + 1 < rows) d = std::min(d, cv::norm(c[(j + 1) * cols + i] - p));
    }
  }
  return d;
}

// The mean grey in a small square patch around p (clamped into the image).
double MeanGrey(const cv::Mat& grey, cv::Point2f p, int radius) {
  const int x = std::clamp(static_cast<int>(std::lround(p.x)), 0, grey.cols - 1);
  const int y = std::clamp(static_cast<int>(std::lround(p.y)), 0, grey.rows - 1);
  const cv::Rect patch =
      cv::Rect(x - radius, y - radius, 2 * radius + 1, 2 * radius + 1) & cv::Rect(0, 0, grey.cols, grey.rows);
  return cv::mean(grey(patch))[0];
}

// Steps (a) and (b) of FindChessboard's canonical order.
void Canonicalise(const cv::Mat& grey, const ChessboardSpec& board, std::vector<cv::Point2f>& c) {
  const int cols = board.cols;
  const cv::Point2f a = c[1] - c[0];
  const cv::Point2f b = c[cols] - c[0];
  if (a.x * b.y - a.y * b.x < 0) {
    for (int j = 0; j < board.rows; ++j) std::reverse(c.begin() + j * cols, c.begin() + (j + 1) * cols);
  }
  if (board.symmetric()) return;
  const size_t last = c.size() - 1;
  const cv::Point2f first_square = c[0] + 0.5f * (c[0] - c[cols + 1]);
  const cv::Point2f last_square = c[last] + 0.5f * (c[last] - c[last - cols - 1]);
  const int radius = std::max(1, static_cast<int>(0.15 * cv::norm(c[0] - c[cols + 1])));
  if (MeanGrey(grey, first_square, radius) >= MeanGrey(grey, last_square, radius))
    std::reverse(c.begin(), c.end());
}

}  // namespace

std::vector<cv::Point2f> CanonicalCornerOrder(const cv::Mat& image, const ChessboardSpec& board,
                                              std::vector<cv::Point2f> corners) {
  board.Validate();
  GRASPKIT_CHECK_ARG(static_cast<int>(corners.size()) == board.corner_count(), "expected ",
                     board.corner_count(), " chessboard corners, got ", corners.size());
  Canonicalise(ToGrey(image), board, corners);
  return corners;
}

ChessboardDetection FindChessboard(const cv::Mat& image, const ChessboardSpec& board) {
  board.Validate();
  const cv::Mat grey = ToGrey(image);
  const cv::Size pattern(board.cols, board.rows);
  ChessboardDetection out;
  std::vector<cv::Point2f> corners;
  bool found = cv::findChessboardCorners(grey, pattern, corners,
                                         cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE);
  if (found) {
    // The search window stays inside the squares around each corner.
    const int half = std::clamp(static_cast<int>(0.4 * MinSpacing(corners, board.cols, board.rows)), 2, 11);
    cv::cornerSubPix(grey, corners, cv::Size(half, half), cv::Size(-1, -1),
                     cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-3));
  } else {
    found = cv::findChessboardCornersSB(
        grey, pattern, corners,
        cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_EXHAUSTIVE | cv::CALIB_CB_ACCURACY);
  }
  if (!found || static_cast<int>(corners.size()) != board.corner_count()) {
    out.reason = internal::Concat("chessboard of ", board.cols, "x", board.rows, " inner corners not found");
    return out;
  }
  Canonicalise(grey, board, corners);
  out.found = true;
  out.corners = std::move(corners);
  out.orientation_ambiguous = board.symmetric();
  return out;
}

void AddChessboardView(BoardObservations& seen, const NamedImage& view, const ChessboardSpec& board) {
  board.Validate();
  seen.orientation_ambiguous = board.symmetric();
  if (view.image.empty()) {
    seen.rejected.push_back({view.name, "could not be decoded"});
    return;
  }
  if (seen.image_size.empty()) seen.image_size = view.image.size();
  if (view.image.size() != seen.image_size) {
    seen.rejected.push_back({view.name, internal::Concat("image is ", view.image.cols, "x", view.image.rows,
                                                         ", expected ", seen.image_size.width, "x",
                                                         seen.image_size.height)});
    return;
  }
  ChessboardDetection d = FindChessboard(view.image, board);
  if (!d) {
    seen.rejected.push_back({view.name, d.reason});
    return;
  }
  seen.found.push_back({view.name, std::move(d.corners)});
}

BoardObservations FindChessboards(const std::vector<NamedImage>& images, const ChessboardSpec& board,
                                  cv::Size expected_size) {
  board.Validate();
  BoardObservations out;
  out.image_size = expected_size;
  out.orientation_ambiguous = board.symmetric();
  for (const NamedImage& view : images) AddChessboardView(out, view, board);
  return out;
}

}  // namespace graspkit::calibration
