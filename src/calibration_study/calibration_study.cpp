#include "graspkit/calibration_study/calibration_study.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "graspkit/calibration/hand_eye_views.h"
#include "graspkit/calibration/intrinsics_calibration.h"
#include "graspkit/core/error.h"
#include "graspkit/core/stats.h"
#include "graspkit/sim_bridge/frame_image.h"
#include "calibration_internal.h"

namespace graspkit::sim {
namespace {

namespace cal = graspkit::calibration;

struct Errors {
  std::vector<double> t_mm, r_deg, fx_pct, fy_pct, pp_px, rms_px;
  std::vector<std::string> failures;
};

}  // namespace

void CalibrationStudyParams::Validate() const {
  GRASPKIT_CHECK_ARG(!view_counts.empty(), "calibration study needs at least one view count");
  for (int n : view_counts) {
    GRASPKIT_CHECK_ARG(n >= 3 && n <= 500, "calibration study view counts must be in [3, 500], got ", n);
  }
  GRASPKIT_CHECK_ARG(seeds >= 1 && seeds <= 100, "calibration study seeds must be in [1, 100], got ", seeds);
}

std::vector<CalibrationStudyRow> RunCalibrationStudy(const SceneParams& cell, const CalibrationStudyParams& params,
                                                     const CalibrationStudyProgress& progress) {
  params.Validate();
  const auto& methods = cal::AllHandEyeMethods();
  std::map<std::pair<int, int>, Errors> errors;  // (view count, method index)
  for (int s = 0; s < params.seeds; ++s) {
    CalibrationViewParams vp = params.views;
    vp.views = *std::max_element(params.view_counts.begin(), params.view_counts.end());
    vp.seed = params.first_seed + s;
    const CalibrationViewSet set = RenderCalibrationViews(cell, vp);
    const cal::ChessboardSpec board = internal::BoardSpecOf(set.board);
    const std::vector<cal::RobotPoseView> poses = internal::RobotPosesOf(set);
    std::vector<cal::NamedImage> images;
    for (size_t i = 0; i < set.views.size(); ++i) images.push_back({poses[i].image, BgrImageOf(set.views[i].frame)});
    const cal::BoardObservations all = cal::FindChessboards(images, board);
    for (int n : params.view_counts) {
      const std::string seed_name = "seed " + std::to_string(vp.seed) + ": ";
      // What the first n views gave.
      std::set<std::string> first;
      for (int i = 0; i < n; ++i) first.insert(poses[i].image);
      cal::BoardObservations seen;
      seen.image_size = all.image_size;
      for (const cal::BoardObservation& o : all.found) {
        if (first.count(o.name)) seen.found.push_back(o);
      }
      for (const cal::RejectedView& r : all.rejected) {
        if (first.count(r.name)) seen.rejected.push_back(r);
      }
      try {
        const cal::IntrinsicsCalibration intr = cal::CalibrateIntrinsics(seen.found, seen.image_size, board);
        const cal::HandEyeComparison cmp =
            cal::CalibrateHandEyeFromViews(seen, poses, board, intr.K, cal::HandEyeSetup::kEyeToHand,
                                           cal::HandEyeMethod::kPark)
                .comparison;
        for (size_t m = 0; m < methods.size(); ++m) {
          Errors& e = errors[{n, static_cast<int>(m)}];
          if (!cmp.methods[m].ok) {
            e.failures.push_back(seed_name + cmp.methods[m].error);
            continue;
          }
          const cal::PoseDifference d = cal::DifferenceBetween(cmp.methods[m].result.X_camera, set.X_BC);
          e.t_mm.push_back(d.translation_mm);
          e.r_deg.push_back(d.rotation_deg);
          e.fx_pct.push_back(100 * std::abs(intr.K.fx / set.camera.fx - 1));
          e.fy_pct.push_back(100 * std::abs(intr.K.fy / set.camera.fy - 1));
          e.pp_px.push_back(std::hypot(intr.K.cx - set.camera.cx, intr.K.cy - set.camera.cy));
          e.rms_px.push_back(intr.rms_px);
        }
      } catch (const std::exception& ex) {
        for (size_t m = 0; m < methods.size(); ++m) {
          errors[{n, static_cast<int>(m)}].failures.push_back(seed_name + ex.what());
        }
      }
    }
    if (progress) progress(s + 1, params.seeds);
  }
  std::vector<CalibrationStudyRow> rows;
  for (int n : params.view_counts) {
    for (size_t m = 0; m < methods.size(); ++m) {
      const Errors& e = errors[{n, static_cast<int>(m)}];
      CalibrationStudyRow row;
      row.views = n;
      row.method = cal::HandEyeMethodName(methods[m]);
      row.runs = static_cast<int>(e.t_mm.size());
      row.failures = e.failures;
      if (row.runs > 0) {
        const SampleSummary t = Summarize(e.t_mm), r = Summarize(e.r_deg);
        row.median_translation_mm = t.median;
        row.max_translation_mm = t.max;
        row.median_rotation_deg = r.median;
        row.max_rotation_deg = r.max;
        row.max_fx_error_pct = Summarize(e.fx_pct).max;
        row.max_fy_error_pct = Summarize(e.fy_pct).max;
        row.max_principal_point_error_px = Summarize(e.pp_px).max;
        row.median_rms_px = Median(e.rms_px);
      }
      rows.push_back(row);
    }
  }
  return rows;
}

}  // namespace graspkit::sim
