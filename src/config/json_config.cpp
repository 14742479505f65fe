#include "graspkit/config/json_config.h"

#include <cmath>
#include <cstdint>
#include <limits>
#include <set>

#include <nlohmann/json.hpp>

#include "graspkit/core/angles.h"
#include "graspkit/core/error.h"
#include "graspkit/core/rotation.h"

namespace graspkit {
namespace {

// Strict keys: every `required` key present, nothing outside `required` ∪ `optional`.
void CheckKeys(const nlohmann::json& j, const std::set<std::string>& required, const std::string& what,
               const std::set<std::string>& optional = {}) {
  GRASPKIT_CHECK_DATA(j.is_object(), what, ": expected a JSON object, got ", j.dump());
  for (const auto& item : j.items()) {
    GRASPKIT_CHECK_DATA(required.count(item.key()) != 0 || optional.count(item.key()) != 0, what,
                        ": unknown key \"", item.key(), "\"");
  }
  for (const std::string& key : required) {
    GRASPKIT_CHECK_DATA(j.contains(key), what, ": missing key \"", key, "\"");
  }
}

double Number(const nlohmann::json& j, const std::string& key, const std::string& what) {
  const nlohmann::json& v = j.at(key);
  GRASPKIT_CHECK_DATA(v.is_number(), what, ": key \"", key, "\" must be a number, got ", v.dump());
  return v.get<double>();
}

int Integer(const nlohmann::json& j, const std::string& key, const std::string& what) {
  const nlohmann::json& v = j.at(key);
  GRASPKIT_CHECK_DATA(v.is_number_integer(), what, ": key \"", key, "\" must be an integer, got ",
                      v.dump());
  const std::int64_t i = v.get<std::int64_t>();
  GRASPKIT_CHECK_DATA(i >= std::numeric_limits<int>::min() && i <= std::numeric_limits<int>::max(), what,
                      ": key \"", key, "\" is out of range, got ", v.dump());
  return static_cast<int>(i);
}

}  // namespace

nlohmann::json ParseJson(const std::string& text, const std::string& what) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw DataError(internal::Concat(what, ": invalid JSON at byte ", e.byte));
  } catch (const nlohmann::json::exception& e) {  // e.g. a number too large for a double
    throw DataError(internal::Concat(what, ": invalid JSON (", e.what(), ")"));
  }
}

CameraIntrinsics IntrinsicsFromJson(const nlohmann::json& j) {
  const std::string what = "camera intrinsics";
  CheckKeys(j, {"fx", "fy", "cx", "cy", "width", "height"}, what);
  CameraIntrinsics K;
  K.fx = Number(j, "fx", what);
  K.fy = Number(j, "fy", what);
  K.cx = Number(j, "cx", what);
  K.cy = Number(j, "cy", what);
  K.width = Integer(j, "width", what);
  K.height = Integer(j, "height", what);
  try {
    K.Validate();
  } catch (const std::invalid_argument& e) {
    throw DataError(e.what());
  }
  return K;
}

nlohmann::json IntrinsicsToJson(const CameraIntrinsics& K) {
  return {{"fx", K.fx}, {"fy", K.fy}, {"cx", K.cx}, {"cy", K.cy}, {"width", K.width}, {"height", K.height}};
}

Eigen::Isometry3d HandEyeFromJson(const nlohmann::json& j) {
  const std::string what = "hand-eye X_BC";
  const nlohmann::json* rows = &j;
  if (j.is_object()) {
    CheckKeys(j, {"X_BC"}, what);
    rows = &j.at("X_BC");
  }
  GRASPKIT_CHECK_DATA(rows->is_array() && rows->size() == 4, what, ": expected 4 rows, got ",
                      rows->is_array() ? std::to_string(rows->size()) : rows->type_name());
  Eigen::Matrix4d M;
  for (int r = 0; r < 4; ++r) {
    const nlohmann::json& row = (*rows)[r];
    GRASPKIT_CHECK_DATA(row.is_array() && row.size() == 4, what, ": row ", r,
                        " must hold 4 numbers, got ", row.dump());
    for (int c = 0; c < 4; ++c) {
      GRASPKIT_CHECK_DATA(row[c].is_number(), what, ": element [", r, "][", c,
                          "] must be a number, got ", row[c].dump());
      M(r, c) = row[c].get<double>();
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
  CheckKeys(j, {"x", "y", "w", "h", "theta_deg"}, what, {"score"});
  Grasp g;
  g.x = Number(j, "x", what);
  g.y = Number(j, "y", what);
  g.w = Number(j, "w", what);
  g.h = Number(j, "h", what);
  g.theta = WrapHalfPi(DegToRad(Number(j, "theta_deg", what)));
  if (j.contains("score")) g.score = Number(j, "score", what);
  GRASPKIT_CHECK_DATA(g.IsFinite(), what, ": values must be finite, got ", j.dump());
  GRASPKIT_CHECK_DATA(g.w >= 0 && g.h >= 0, what, ": w and h must be >= 0, got w=", g.w, " h=", g.h);
  return g;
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

nlohmann::json HandEyeToJson(const Eigen::Isometry3d& X_BC) {
  nlohmann::json rows = nlohmann::json::array();
  const Eigen::Matrix4d M = X_BC.matrix();
  for (int r = 0; r < 4; ++r) rows.push_back({M(r, 0), M(r, 1), M(r, 2), M(r, 3)});
  return {{"X_BC", rows}};
}

}  // namespace graspkit
