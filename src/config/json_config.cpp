#include "graspkit/config/json_config.h"

#include <cmath>

#include <nlohmann/json.hpp>

#include "graspkit/core/angles.h"
#include "graspkit/core/error.h"
#include "graspkit/core/text.h"
#include "graspkit/core/rotation.h"

namespace graspkit {

using config::ObjectReader;
using config::Summarize;

namespace {
// The middle half of the image, each way: where IntrinsicsFromJson requires the lens model to invert.
constexpr double kCentralFraction = 0.5;
}  // namespace

CameraIntrinsics IntrinsicsFromJson(const nlohmann::json& j) {
  ObjectReader r(j, "camera intrinsics");
  CameraIntrinsics K;
  K.fx = r.Number("fx");
  K.fy = r.Number("fy");
  K.cx = r.Number("cx");
  K.cy = r.Number("cy");
  K.width = r.Integer("width");
  K.height = r.Integer("height");
  if (r.Read("distortion", K.distortion, ObjectReader::kOptional)) {
    const size_t n = K.distortion.size();
    GRASPKIT_CHECK_DATA(n == 4 || n == 5 || n == 8, r.Where("distortion"),
                        " must hold 4, 5 or 8 numbers (k1, k2, p1, p2[, k3[, k4, k5, k6]], OpenCV's order), got ",
                        n);
  }
  r.Finish();
  try {
    K.Validate();
  } catch (const std::invalid_argument& e) {
    throw DataError(e.what());
  }
  // Distortion that folds over in the middle of the image is no lens: a bad file, found when it is
  // read. Nearer the corners a fitted polynomial may fold where the calibration views did not
  // reach; a grasp there is refused when it is deprojected (GraspToBase).
  try {
    CheckDistortionInvertible(K, kCentralFraction);
  } catch (const std::invalid_argument& e) {
    throw DataError(std::string("camera intrinsics: ") + e.what());
  }
  return K;
}

nlohmann::json IntrinsicsToJson(const CameraIntrinsics& K) {
  nlohmann::json j = {{"fx", K.fx}, {"fy", K.fy}, {"cx", K.cx}, {"cy", K.cy}, {"width", K.width}, {"height", K.height}};
  if (!K.distortion.empty()) j["distortion"] = K.distortion;
  return j;
}

Eigen::Isometry3d HandEyeFromJson(const nlohmann::json& j) {
  const std::string what = "hand-eye X_BC";
  const nlohmann::json* rows = &j;
  if (j.is_object()) {
    ObjectReader r(j, what);
    rows = r.Find("X_BC");
    r.Finish();
  }
  GRASPKIT_CHECK_DATA(rows->is_array() && rows->size() == 4, what, ": expected 4 rows, got ",
                      rows->is_array() ? std::to_string(rows->size()) : rows->type_name());
  Eigen::Matrix4d M;
  for (int r = 0; r < 4; ++r) {
    const nlohmann::json& row = (*rows)[r];
    GRASPKIT_CHECK_DATA(row.is_array() && row.size() == 4, what, ": row ", r,
                        " must hold 4 numbers, got ", Summarize(row));
    for (int c = 0; c < 4; ++c) {
      M(r, c) = config::AsNumber(row[c], internal::Concat(what, ": element [", r, "][", c, "]"));
      GRASPKIT_CHECK_DATA(std::isfinite(M(r, c)), what, ": element [", r, "][", c, "] is not finite");
    }
  }
  GRASPKIT_CHECK_DATA((M.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() < 1e-9, what,
                      ": last row must be 0 0 0 1, got ", M(3, 0), " ", M(3, 1), " ", M(3, 2), " ", M(3, 3));
  const Eigen::Matrix3d R = M.topLeftCorner<3, 3>();
  GRASPKIT_CHECK_DATA(IsRotation(R, 1e-6), what, ": rotation part is not orthonormal with det +1 (det = ",
                      R.determinant(), ")");
  Eigen::Isometry3d X_BC = Eigen::Isometry3d::Identity();
  X_BC.linear() = R;
  X_BC.translation() = M.topRightCorner<3, 1>();
  return X_BC;
}

Grasp GraspFromJson(const nlohmann::json& j, const std::string& what) {
  ObjectReader r(j, what);
  Grasp g;
  g.x = r.Number("x");
  g.y = r.Number("y");
  g.w = r.Number("w");
  g.h = r.Number("h");
  g.theta = WrapHalfPi(DegToRad(r.Number("theta_deg")));
  r.Read("score", g.score, ObjectReader::kOptional);
  r.Finish();
  GRASPKIT_CHECK_DATA(g.IsFinite(), what, ": values must be finite, got ", Summarize(j));
  GRASPKIT_CHECK_DATA(g.w >= 0 && g.h >= 0, what, ": w and h must be >= 0, got w=", g.w, " h=", g.h);
  return g;
}

nlohmann::json GripperPoseToJson(const GripperPose& pose) {
  const Eigen::Matrix3d& R = pose.X_BG.linear();
  const Eigen::Quaterniond q(R);
  const Eigen::Vector3d rpy = RpyFromRotation(R);
  const Eigen::Vector3d& p = pose.X_BG.translation();
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) rows.push_back({R(r, 0), R(r, 1), R(r, 2)});
  return {{"p_BG_m", {p.x(), p.y(), p.z()}},
          {"R_BG", rows},
          {"quaternion_wxyz", {q.w(), q.x(), q.y(), q.z()}},
          {"rpy_deg", {RadToDeg(rpy.x()), RadToDeg(rpy.y()), RadToDeg(rpy.z())}},
          {"opening_m", pose.opening_m},
          {"jaw_m", pose.jaw_m},
          {"depth_m", pose.depth_m},
          {"depth_valid_pixels", pose.depth_valid_pixels}};
}

nlohmann::json GraspToJson(const Grasp& g) {
  return {{"x", g.x}, {"y", g.y}, {"w", g.w}, {"h", g.h}, {"theta_deg", RadToDeg(g.theta)}, {"score", g.score}};
}

std::vector<Grasp> GraspListFromJson(const nlohmann::json& j, const std::string& what) {
  GRASPKIT_CHECK_DATA(j.is_array(), what, ": expected an array of grasps, got ", j.type_name());
  std::vector<Grasp> out;
  out.reserve(j.size());
  for (size_t i = 0; i < j.size(); ++i) out.push_back(GraspFromJson(j[i], what + "[" + std::to_string(i) + "]"));
  return out;
}

Predictions PredictionsFromJson(const nlohmann::json& j, const std::string& what) {
  GRASPKIT_CHECK_DATA(j.is_object(), what, ": expected an object mapping sample names to grasp lists, got ",
                      j.type_name());
  Predictions out;
  for (const auto& item : j.items()) {
    out[item.key()] = GraspListFromJson(item.value(), what + ": " + EscapeForMessage(item.key()));
  }
  return out;
}

nlohmann::json PredictionsToJson(const Predictions& predictions) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [name, grasps] : predictions) {
    nlohmann::json list = nlohmann::json::array();
    for (const Grasp& g : grasps) list.push_back(GraspToJson(g));
    j[name] = list;
  }
  return j;
}

nlohmann::json TransformToJson(const Eigen::Isometry3d& X) {
  nlohmann::json rows = nlohmann::json::array();
  const Eigen::Matrix4d M = X.matrix();
  for (int r = 0; r < 4; ++r) rows.push_back({M(r, 0), M(r, 1), M(r, 2), M(r, 3)});
  return rows;
}

nlohmann::json HandEyeToJson(const Eigen::Isometry3d& X_BC) { return {{"X_BC", TransformToJson(X_BC)}}; }

}  // namespace graspkit
