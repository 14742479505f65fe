#include "graspkit/calibration/calibration_report.h"

#include <algorithm>
#include <cctype>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "graspkit/config/json_config.h"
#include "graspkit/core/angles.h"
#include "graspkit/core/error.h"
#include "graspkit/core/rotation.h"
#include "graspkit/core/text.h"
#include "graspkit/data/cornell.h"

namespace graspkit::calibration {
namespace fs = std::filesystem;

bool ParseBoardSize(const std::string& text, ChessboardSpec& board) {
  const size_t x = text.find('x');
  if (x == std::string::npos || x == 0 || x + 1 == text.size()) return false;
  const auto number = [](const std::string& s, int& out) {
    if (s.size() > 4 || !std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); }))
      return false;
    out = std::stoi(s);
    return out >= 2 && out <= 1000;
  };
  int cols = 0, rows = 0;
  if (!number(text.substr(0, x), cols) || !number(text.substr(x + 1), rows)) return false;
  board.cols = cols;
  board.rows = rows;
  return true;
}

ChessboardSpec BoardFromSize(const std::string& cols_x_rows, double square_m) {
  ChessboardSpec board;
  if (!ParseBoardSize(cols_x_rows, board)) {
    throw std::invalid_argument("must be COLSxROWS inner corners, both integers >= 2 (e.g. 9x6), got \"" +
                                cols_x_rows + "\"");
  }
  board.square_m = square_m;
  return board;
}

void CheckImageFolder(const fs::path& dir, const std::string& what) {
  std::error_code ec;
  GRASPKIT_CHECK_DATA(fs::is_directory(dir, ec), what, ": ", dir.string(),
                      fs::exists(dir, ec) ? " is not a folder" : " does not exist");
}

std::vector<fs::path> ListCalibrationImages(const fs::path& dir, const std::string& what) {
  CheckImageFolder(dir, what);
  std::vector<fs::path> out;
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    std::string ext = e.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    const bool image =
        ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".bmp" || ext == ".tif" || ext == ".tiff";
    if (image && e.is_regular_file()) out.push_back(e.path());
  }
  GRASPKIT_CHECK_DATA(!out.empty(), what, ": no .png, .jpg, .jpeg, .bmp, .tif or .tiff images in ",
                      dir.string());
  std::sort(out.begin(), out.end());
  return out;
}

BoardObservations FindChessboardsInFiles(const fs::path& dir, const std::vector<std::string>& names,
                                         const ChessboardSpec& board, cv::Size expected_size) {
  BoardObservations seen;
  seen.image_size = expected_size;
  for (const std::string& name : names) {
    const fs::path path = dir / name;
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) {
      seen.rejected.push_back({name, "file not found"});
      continue;
    }
    cv::Mat image;
    try {
      image = ReadRgbImage(path);
    } catch (const DataError& e) {
      // The reason without the path, which the report already names.
      std::string why = OneLine(e.what());
      const std::string p = path.string();
      if (why.rfind(p + ": ", 0) == 0) why.erase(0, p.size() + 2);
      const size_t at = why.find(" " + p);
      if (at != std::string::npos) why.erase(at, p.size() + 1);
      seen.rejected.push_back({name, why});
      continue;
    }
    AddChessboardView(seen, {name, image}, board);
  }
  return seen;
}

std::string SymmetricBoardWarning(const ChessboardSpec& board, bool hand_eye) {
  const std::string head = "a " + std::to_string(board.cols) + "x" + std::to_string(board.rows) +
                           " board (cols + rows even) looks the same turned by 180 degrees, so its corner 0 "
                           "cannot be told apart from its last corner";
  return head + (hand_eye ? ": views may disagree on the board frame; use an asymmetric board such as 9x6"
                          : " (harmless for intrinsics; hand-eye needs an asymmetric board such as 9x6)");
}

nlohmann::json RejectedViewsToJson(const std::vector<RejectedView>& rejected) {
  nlohmann::json j = nlohmann::json::array();
  for (const RejectedView& v : rejected) j.push_back({{"image", v.name}, {"reason", v.reason}});
  return j;
}

namespace {

void AppendRejected(std::string* out, const std::vector<RejectedView>& rejected) {
  for (const RejectedView& v : rejected)
    Appendf(out, "rejected             %s: %s\n", v.name.c_str(), v.reason.c_str());
}

void AppendPose(std::string* out, const std::string& label, const Eigen::Isometry3d& X, const char* what) {
  const Eigen::Vector3d& p = X.translation();
  const Eigen::Vector3d rpy = RpyFromRotation(X.linear());
  Appendf(out, "%-20s p %.5f %.5f %.5f m  rpy %.3f %.3f %.3f deg  (%s)\n", label.c_str(), p.x(), p.y(), p.z(),
          RadToDeg(rpy.x()), RadToDeg(rpy.y()), RadToDeg(rpy.z()), what);
}

nlohmann::json SummaryToJson(const ResidualSummary& s) {
  return {{"median_translation_mm", s.median_translation_mm},
          {"max_translation_mm", s.max_translation_mm},
          {"median_rotation_deg", s.median_rotation_deg},
          {"max_rotation_deg", s.max_rotation_deg}};
}

}  // namespace

std::string FormatIntrinsicsReport(const IntrinsicsCalibration& c, const ChessboardSpec& board,
                                   size_t total) {
  const CameraIntrinsics& K = c.K;
  std::string out;
  Appendf(&out, "intrinsics from %zu of %zu images (board %dx%d inner corners, %.1f mm squares)\n",
          c.views.size(), total, board.cols, board.rows, 1000 * board.square_m);
  AppendRejected(&out, c.rejected);
  Appendf(&out, "RMS reprojection     %.4f px\n", c.rms_px);
  Appendf(&out, "fx fy                %.3f %.3f px\n", K.fx, K.fy);
  Appendf(&out, "cx cy                %.3f %.3f px\n", K.cx, K.cy);
  Appendf(&out, "image size           %dx%d\n", K.width, K.height);
  out += "distortion           ";
  static const char* kNames[] = {"k1", "k2", "p1", "p2", "k3", "k4", "k5", "k6"};
  for (size_t i = 0; i < K.distortion.size(); ++i)
    Appendf(&out, "%s%s %.6g", i ? "  " : "", kNames[i], K.distortion[i]);
  out += K.distortion.empty() ? "none\n" : "\n";
  if (!c.not_invertible.empty()) {
    Appendf(
        &out,
        "distortion note      %s: a grasp there cannot be deprojected (views that reach the image corners, "
        "or --distortion 4, give a model that holds there)\n",
        c.not_invertible.c_str());
  }
  out += "per-view RMS (px)\n";
  for (const ViewReprojection& v : c.views) Appendf(&out, "  %-30s %.4f\n", v.name.c_str(), v.rms_px);
  return out;
}

nlohmann::json IntrinsicsReportToJson(const IntrinsicsCalibration& c, const ChessboardSpec& board,
                                      size_t total) {
  nlohmann::json views = nlohmann::json::array();
  for (const ViewReprojection& v : c.views) views.push_back({{"image", v.name}, {"rms_px", v.rms_px}});
  return {{"camera", IntrinsicsToJson(c.K)},
          {"distortion", c.K.distortion},
          {"rms_px", c.rms_px},
          {"board", ChessboardToJson(board)},
          {"images", total},
          {"views", views},
          {"rejected", RejectedViewsToJson(c.rejected)},
          {"distortion_inverts_everywhere", c.not_invertible.empty()},
          {"distortion_note", c.not_invertible}};
}

std::string CameraTransformName(HandEyeSetup setup) {
  return setup == HandEyeSetup::kEyeToHand ? "X_BC" : "X_FC";
}
std::string BoardTransformName(HandEyeSetup setup) {
  return setup == HandEyeSetup::kEyeToHand ? "X_FM" : "X_BM";
}

std::string FormatHandEyeReport(const BoardViewsHandEye& r, size_t total) {
  const HandEyeComparison& cmp = r.comparison;
  const HandEyeCalibration& c = cmp.chosen;
  const std::string camera = CameraTransformName(c.setup), board = BoardTransformName(c.setup);
  const bool to_hand = c.setup == HandEyeSetup::kEyeToHand;
  std::string out;
  Appendf(&out, "hand-eye (%s, %s) from %zu of %zu views\n", HandEyeSetupName(c.setup).c_str(),
          HandEyeMethodName(c.method).c_str(), r.views.size(), total);
  AppendRejected(&out, r.rejected);
  Appendf(&out, "%s (camera in %s)\n", camera.c_str(), to_hand ? "base" : "flange");
  const Eigen::Matrix4d M = c.X_camera.matrix();
  for (int i = 0; i < 4; ++i)
    Appendf(&out, "  %10.6f %10.6f %10.6f %10.6f\n", M(i, 0), M(i, 1), M(i, 2), M(i, 3));
  AppendPose(&out, camera, c.X_camera, to_hand ? "camera in base" : "camera in flange");
  AppendPose(&out, board, c.X_board, to_hand ? "board in flange" : "board in base");
  const ResidualSummary& s = c.summary;
  Appendf(&out,
          "residuals            median %.3f mm %.4f deg, max %.3f mm %.4f deg (board through the robot vs "
          "seen by "
          "the camera)\n",
          s.median_translation_mm, s.median_rotation_deg, s.max_translation_mm, s.max_rotation_deg);
  out += "per view             residual mm, deg; board fit px\n";
  for (size_t i = 0; i < r.views.size(); ++i) {
    Appendf(&out, "  %-30s %8.3f %8.4f %8.4f\n", r.views[i].image.c_str(), c.residuals[i].translation_mm,
            c.residuals[i].rotation_deg, r.views[i].pnp_rms_px);
  }
  Appendf(&out, "methods              %s from %s's; residual median\n", camera.c_str(),
          HandEyeMethodName(c.method).c_str());
  for (const HandEyeMethodResult& m : cmp.methods) {
    if (!m.ok) {
      Appendf(&out, "  %-11s failed: %s\n", HandEyeMethodName(m.method).c_str(), m.error.c_str());
      continue;
    }
    Appendf(&out, "  %-11s %8.3f mm %8.4f deg; %.3f mm %.4f deg%s\n", HandEyeMethodName(m.method).c_str(),
            m.from_chosen.translation_mm, m.from_chosen.rotation_deg, m.result.summary.median_translation_mm,
            m.result.summary.median_rotation_deg, m.method == c.method ? "  (chosen)" : "");
  }
  Appendf(&out, "spread across methods %.3f mm %.4f deg (largest difference from %s)\n",
          cmp.spread.translation_mm, cmp.spread.rotation_deg, HandEyeMethodName(c.method).c_str());
  return out;
}

nlohmann::json HandEyeReportToJson(const BoardViewsHandEye& r, size_t total) {
  const HandEyeComparison& cmp = r.comparison;
  const HandEyeCalibration& c = cmp.chosen;
  const std::string camera = CameraTransformName(c.setup);
  nlohmann::json views = nlohmann::json::array();
  for (size_t i = 0; i < r.views.size(); ++i) {
    views.push_back({{"image", r.views[i].image},
                     {"translation_mm", c.residuals[i].translation_mm},
                     {"rotation_deg", c.residuals[i].rotation_deg},
                     {"pnp_rms_px", r.views[i].pnp_rms_px}});
  }
  nlohmann::json methods = nlohmann::json::array();
  for (const HandEyeMethodResult& m : cmp.methods) {
    nlohmann::json j = {{"method", HandEyeMethodName(m.method)}, {"ok", m.ok}};
    if (!m.ok) j["error"] = m.error;
    if (m.ok) {
      j[camera] = TransformToJson(m.result.X_camera);
      j["from_chosen"] = {{"translation_mm", m.from_chosen.translation_mm},
                          {"rotation_deg", m.from_chosen.rotation_deg}};
      j["residuals"] = SummaryToJson(m.result.summary);
    }
    methods.push_back(std::move(j));
  }
  return {
      {"setup", HandEyeSetupName(c.setup)},
      {"method", HandEyeMethodName(c.method)},
      {camera, TransformToJson(c.X_camera)},
      {BoardTransformName(c.setup), TransformToJson(c.X_board)},
      {"residuals", SummaryToJson(c.summary)},
      {"views", views},
      {"images", total},
      {"rejected", RejectedViewsToJson(r.rejected)},
      {"methods", methods},
      {"spread", {{"translation_mm", cmp.spread.translation_mm}, {"rotation_deg", cmp.spread.rotation_deg}}}};
}

DistortionModel ParseDistortionModel(const std::string& d) {
  if (d == "0") return DistortionModel::kNone;
  if (d == "4") return DistortionModel::kFour;
  if (d == "5") return DistortionModel::kFive;
  if (d == "8") return DistortionModel::kRational;
  throw std::invalid_argument("distortion: expected 0, 4, 5 or 8 coefficients, got \"" + d + "\"");
}

FolderIntrinsics CalibrateIntrinsicsFromFolder(const std::filesystem::path& dir, const std::string& what,
                                               const ChessboardSpec& board, const IntrinsicsParams& params) {
  std::vector<std::string> names;
  for (const std::filesystem::path& p : ListCalibrationImages(dir, what)) names.push_back(p.filename().string());
  const BoardObservations seen = FindChessboardsInFiles(dir, names, board);
  RequireViews("intrinsics calibration", seen.found.size(), names.size(), seen.rejected);
  FolderIntrinsics out;
  out.calibration = CalibrateIntrinsics(seen.found, seen.image_size, board, params);
  out.calibration.rejected = seen.rejected;
  out.images = names.size();
  return out;
}

BoardViewsHandEye CalibrateHandEyeFromFolder(const std::filesystem::path& dir, const std::string& what,
                                             const std::vector<RobotPoseView>& poses, const ChessboardSpec& board,
                                             const CameraIntrinsics& K, HandEyeSetup setup, HandEyeMethod method) {
  CheckImageFolder(dir, what);
  std::vector<std::string> names;
  for (const RobotPoseView& p : poses) names.push_back(p.image);
  const BoardObservations seen = FindChessboardsInFiles(dir, names, board, cv::Size(K.width, K.height));
  return CalibrateHandEyeFromViews(seen, poses, board, K, setup, method);
}

nlohmann::json HandEyeOutputJson(const BoardViewsHandEye& r, HandEyeSetup setup) {
  return {{CameraTransformName(setup), TransformToJson(r.comparison.chosen.X_camera)}};
}

}  // namespace graspkit::calibration
