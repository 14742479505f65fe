#include "graspkit/calibration/intrinsics_calibration.h"

#include <cmath>

#include <opencv2/calib3d.hpp>

#include "graspkit/core/error.h"
#include "cv_helpers.h"

namespace graspkit::calibration {
namespace {

int CalibrationFlags(DistortionModel model) {
  switch (model) {
    case DistortionModel::kNone:
      return cv::CALIB_FIX_K1 | cv::CALIB_FIX_K2 | cv::CALIB_FIX_K3 | cv::CALIB_ZERO_TANGENT_DIST;
    case DistortionModel::kFour:
      return cv::CALIB_FIX_K3;
    case DistortionModel::kFive:
      return 0;
    case DistortionModel::kRational:
      return cv::CALIB_RATIONAL_MODEL;
  }
  return 0;
}

int CoefficientCount(DistortionModel model) {
  switch (model) {
    case DistortionModel::kNone:
      return 0;
    case DistortionModel::kFour:
      return 4;
    case DistortionModel::kFive:
      return 5;
    case DistortionModel::kRational:
      return 8;
  }
  return 0;
}

}  // namespace

IntrinsicsCalibration CalibrateIntrinsics(const std::vector<BoardObservation>& views, cv::Size image_size,
                                          const ChessboardSpec& board, const IntrinsicsParams& params) {
  board.Validate();
  GRASPKIT_CHECK_ARG(params.min_views >= 3, "intrinsics min_views must be >= 3, got ", params.min_views);
  GRASPKIT_CHECK_ARG(image_size.width > 0 && image_size.height > 0, "image size must be positive, got ",
                     image_size.width, "x", image_size.height);
  GRASPKIT_CHECK_DATA(static_cast<int>(views.size()) >= params.min_views,
                      "intrinsics calibration needs at least ", params.min_views,
                      " views with the board found, got ", views.size());
  const std::vector<cv::Point3f> object = detail::ObjectPoints(board);
  std::vector<std::vector<cv::Point3f>> object_points;
  std::vector<std::vector<cv::Point2f>> image_points;
  for (const BoardObservation& v : views) {
    GRASPKIT_CHECK_ARG(static_cast<int>(v.corners.size()) == board.corner_count(), "view ", v.name, " holds ",
                       v.corners.size(), " corners, expected ", board.corner_count());
    object_points.push_back(object);
    image_points.push_back(v.corners);
  }
  cv::Mat camera_matrix, dist;
  std::vector<cv::Mat> rvecs, tvecs;
  const int n = CoefficientCount(params.distortion);
  IntrinsicsCalibration out;
  out.rms_px =
      cv::calibrateCamera(object_points, image_points, image_size, camera_matrix, dist, rvecs, tvecs,
                          CalibrationFlags(params.distortion),
                          cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-12));
  CameraIntrinsics& K = out.K;
  K.fx = camera_matrix.at<double>(0, 0);
  K.fy = camera_matrix.at<double>(1, 1);
  K.cx = camera_matrix.at<double>(0, 2);
  K.cy = camera_matrix.at<double>(1, 2);
  K.width = image_size.width;
  K.height = image_size.height;
  dist = dist.reshape(1, 1);
  for (int i = 0; i < n; ++i) K.distortion.push_back(i < dist.cols ? dist.at<double>(0, i) : 0.0);
  GRASPKIT_CHECK_DATA(std::isfinite(out.rms_px) && K.fx > 0 && K.fy > 0,
                      "intrinsics calibration diverged (fx ", K.fx, ", fy ", K.fy, ", RMS ", out.rms_px,
                      " px)");
  // A polynomial fitted to views that miss part of the image may fold over there: say so with the fit.
  try {
    CheckDistortionInvertible(K);
  } catch (const std::invalid_argument& e) {
    out.not_invertible = e.what();
  }
  for (size_t v = 0; v < views.size(); ++v) {
    out.views.push_back(
        {views[v].name, detail::ReprojectionRms(object, rvecs[v], tvecs[v], camera_matrix, dist, views[v].corners)});
  }
  return out;
}

IntrinsicsCalibration CalibrateIntrinsics(const std::vector<NamedImage>& images, const ChessboardSpec& board,
                                          const IntrinsicsParams& params) {
  BoardObservations seen = FindChessboards(images, board);
  RequireViews("intrinsics calibration", seen.found.size(), images.size(), seen.rejected, params.min_views);
  IntrinsicsCalibration out = CalibrateIntrinsics(seen.found, seen.image_size, board, params);
  out.rejected = std::move(seen.rejected);
  out.orientation_ambiguous = seen.orientation_ambiguous;
  return out;
}

}  // namespace graspkit::calibration
