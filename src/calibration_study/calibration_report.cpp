// What `graspkit sim calibration-views` and `sim calibration-study` print.
#include <nlohmann/json.hpp>

#include "graspkit/calibration/board.h"
#include "graspkit/calibration_study/calibration_folder.h"
#include "graspkit/calibration_study/calibration_study.h"
#include "graspkit/config/json_config.h"
#include "graspkit/core/text.h"

namespace graspkit::sim {

nlohmann::json CalibrationViewSetJson(const CalibrationViewSet& set, const std::vector<std::filesystem::path>& written) {
  std::vector<std::string> files;
  for (const auto& w : written) files.push_back(w.string());
  return {{"views", set.views.size()},
          {"draws", set.draws},
          {"robot", set.robot},
          {"board", calibration::ChessboardToJson({set.board.cols, set.board.rows, set.board.square_m})},
          {"camera", IntrinsicsToJson(set.camera)},
          {"X_BC", TransformToJson(set.X_BC)},
          {"written", files}};
}

std::string FormatCalibrationViewSet(const CalibrationViewSet& set, const std::filesystem::path& dir) {
  std::string s;
  Appendf(&s, "%zu views of a %dx%d chessboard (%.0f mm squares) held by the %s, %d board poses drawn\n",
          set.views.size(), set.board.cols, set.board.rows, 1000 * set.board.square_m, set.robot.c_str(), set.draws);
  Appendf(&s, "wrote %s: view_000.png .. view_%03zu.png, poses.json, board.json, truth/{camera,X_BC,X_FM}.json\n",
          dir.string().c_str(), set.views.size() - 1);
  return s;
}

nlohmann::json CalibrationStudyJson(const std::vector<CalibrationStudyRow>& rows) {
  nlohmann::json j = nlohmann::json::array();
  for (const auto& r : rows) {
    j.push_back({{"views", r.views},
                 {"method", r.method},
                 {"runs", r.runs},
                 {"failures", r.failures},
                 {"median_translation_mm", r.median_translation_mm},
                 {"max_translation_mm", r.max_translation_mm},
                 {"median_rotation_deg", r.median_rotation_deg},
                 {"max_rotation_deg", r.max_rotation_deg},
                 {"max_fx_error_pct", r.max_fx_error_pct},
                 {"max_fy_error_pct", r.max_fy_error_pct},
                 {"max_principal_point_error_px", r.max_principal_point_error_px},
                 {"median_rms_px", r.median_rms_px}});
  }
  return j;
}

std::string FormatCalibrationStudy(const std::vector<CalibrationStudyRow>& rows, const std::string& robot,
                                   const CalibrationStudyParams& params) {
  std::string s;
  Appendf(&s, "eye-to-hand, %s, %d seeds from %llu; X_BC error against the truth (median / max over the seeds)\n",
          robot.c_str(), params.seeds, static_cast<unsigned long long>(params.first_seed));
  s += "| views | method     | runs | X_BC mm (med / max) | X_BC deg (med / max) | fx, fy max err % | pp max px | rms px |\n";
  s += "|------:|------------|-----:|--------------------:|---------------------:|-----------------:|----------:|-------:|\n";
  for (const auto& r : rows) {
    Appendf(&s, "| %5d | %-10s | %4d | %8.3f / %8.3f | %8.4f / %8.4f | %6.3f, %6.3f | %9.2f | %6.3f |\n", r.views,
            r.method.c_str(), r.runs, r.median_translation_mm, r.max_translation_mm, r.median_rotation_deg,
            r.max_rotation_deg, r.max_fx_error_pct, r.max_fy_error_pct, r.max_principal_point_error_px,
            r.median_rms_px);
    for (const std::string& f : r.failures) s += "        failed: " + f + "\n";
  }
  return s;
}

}  // namespace graspkit::sim
