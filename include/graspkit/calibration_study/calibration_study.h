#pragma once
/// @file
/// How well calibration recovers the simulated rig's truth, against the number of views and the
/// hand-eye method (docs/calibration.md; `graspkit sim calibration-study`). Part of
/// graspkit::calibration_study.

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "graspkit/sim/calibration_views.h"

namespace graspkit::sim {

struct CalibrationStudyParams {
  std::vector<int> view_counts{5, 10, 15, 25};  ///< Each a prefix of one seed's views. @pre each in [3, 500].
  int seeds = 5;                                ///< Independent view sets. @pre in [1, 100].
  std::uint64_t first_seed = 1;                 ///< Seeds first_seed .. first_seed + seeds − 1.
  CalibrationViewParams views;                  ///< Board and pose ranges (`views` and `seed` are set here).

  /// @throws std::invalid_argument naming the first bad field.
  void Validate() const;
};

/// One (view count, method) cell over the seeds: the error of the calibrated camera against the
/// truth. Intrinsics are the same for every method of a view count.
struct CalibrationStudyRow {
  int views = 0;
  std::string method;  ///< "tsai", "park", "horaud", "andreff", "daniilidis".
  int runs = 0;        ///< Seeds whose calibration succeeded.
  std::vector<std::string> failures;  ///< "seed S: why" for those that did not.
  double median_translation_mm = 0, max_translation_mm = 0;  ///< |t(X_BC) − t(truth)|.
  double median_rotation_deg = 0, max_rotation_deg = 0;      ///< Angle of R(X_BC)ᵀ·R(truth).
  double max_fx_error_pct = 0, max_fy_error_pct = 0;         ///< |f / f_truth − 1|, percent.
  double max_principal_point_error_px = 0;                   ///< |(cx, cy) − truth|.
  double median_rms_px = 0;                                  ///< Intrinsics' reprojection RMS.
};

/// Called after each seed's views are rendered and calibrated: (seeds done, seeds).
using CalibrationStudyProgress = std::function<void(int done, int total)>;

/// Renders each seed's views (RenderCalibrationViews, the largest view count), calibrates the
/// intrinsics (5 distortion coefficients), each view's board pose and the hand-eye transform
/// (eye-to-hand, all five methods) from the first N views for every N, and compares with the
/// truth. Rows in view-count order, then the methods' order.
/// @throws std::invalid_argument as CalibrationStudyParams::Validate; DataError as
///   RenderCalibrationViews.
std::vector<CalibrationStudyRow> RunCalibrationStudy(const SceneParams& cell, const CalibrationStudyParams& params,
                                                     const CalibrationStudyProgress& progress = {});

/// `graspkit sim calibration-study --json`'s rows: {"views", "method", "runs", "failures",
/// "median_translation_mm", ..., "median_rms_px"} each.
nlohmann::json CalibrationStudyJson(const std::vector<CalibrationStudyRow>& rows);

/// The study as a Markdown table (docs/calibration.md's), headed by the arm and the seeds.
std::string FormatCalibrationStudy(const std::vector<CalibrationStudyRow>& rows, const std::string& robot,
                                   const CalibrationStudyParams& params);

}  // namespace graspkit::sim
