#include "graspkit/calibration/robot_poses.h"

#include <cmath>
#include <set>

#include <nlohmann/json.hpp>

#include "graspkit/calibration/hand_eye.h"
#include "graspkit/config/strict_json.h"
#include "graspkit/core/error.h"
#include "graspkit/core/text.h"

namespace graspkit::calibration {
namespace {

using config::ObjectReader;

// The array at `key` when present, checked to hold `n` finite numbers.
std::optional<std::vector<double>> ReadArray(ObjectReader& r, const std::string& key, size_t n) {
  std::vector<double> v;
  if (!r.Read(key, v, ObjectReader::kOptional)) return std::nullopt;
  GRASPKIT_CHECK_DATA(v.size() == n, r.Where(key), " must hold ", n, " numbers, got ", v.size());
  for (const double x : v)
    GRASPKIT_CHECK_DATA(std::isfinite(x), r.Where(key), " holds a value that is not finite");
  return v;
}

Eigen::Quaterniond UnitQuaternion(const ObjectReader& r, const std::string& key,
                                  const Eigen::Quaterniond& q) {
  const double norm = q.norm();
  GRASPKIT_CHECK_DATA(std::abs(norm - 1.0) <= 1e-3, r.Where(key), " must have norm 1 (within 1e-3), got ",
                      norm);
  return q.normalized();
}

// The rotation given by exactly one of the three keys, or nullopt when none is.
std::optional<Eigen::Matrix3d> ReadRotation(ObjectReader& r) {
  const auto rv = ReadArray(r, "rotation_vector_rad", 3);
  const auto wxyz = ReadArray(r, "quaternion_wxyz", 4);
  const auto xyzw = ReadArray(r, "quaternion_xyzw", 4);
  const int given = int(rv.has_value()) + int(wxyz.has_value()) + int(xyzw.has_value());
  GRASPKIT_CHECK_DATA(
      given <= 1, r.what(), " gives ", given,
      " rotations; give exactly one of rotation_vector_rad, quaternion_wxyz, quaternion_xyzw");
  if (rv) {
    const Eigen::Vector3d v((*rv)[0], (*rv)[1], (*rv)[2]);
    const double angle = v.norm();
    if (angle < 1e-15) return Eigen::Matrix3d::Identity();
    return Eigen::AngleAxisd(angle, v / angle).toRotationMatrix();
  }
  if (wxyz) {
    const auto& q = *wxyz;
    return UnitQuaternion(r, "quaternion_wxyz", Eigen::Quaterniond(q[0], q[1], q[2], q[3]))
        .toRotationMatrix();
  }
  if (xyzw) {
    const auto& q = *xyzw;
    return UnitQuaternion(r, "quaternion_xyzw", Eigen::Quaterniond(q[3], q[0], q[1], q[2]))
        .toRotationMatrix();
  }
  return std::nullopt;
}

RobotPoseView ReadView(const nlohmann::json& v, size_t index, const std::optional<RobotModel>& robot) {
  std::string where = "robot poses: views[" + std::to_string(index) + "]";
  if (v.is_object() && v.contains("image") && v["image"].is_string()) {
    where += " (" + QuoteForMessage(v["image"].get<std::string>()) + ")";
  }
  ObjectReader r(v, where);
  RobotPoseView out;
  r.Read("image", out.image);
  const auto position = ReadArray(r, "position_m", 3);
  const auto rotation = ReadRotation(r);
  const auto joints = ReadArray(r, "joints_rad", 6);
  r.Finish();
  GRASPKIT_CHECK_DATA(!out.image.empty(), where, ": key \"image\" must not be empty");
  GRASPKIT_CHECK_DATA(position.has_value() == rotation.has_value(), where,
                      position ? ": position_m needs a rotation (rotation_vector_rad, quaternion_wxyz or "
                                 "quaternion_xyzw)"
                               : ": a rotation needs position_m");
  GRASPKIT_CHECK_DATA(position || joints, where,
                      " gives neither a flange pose (position_m and a rotation) nor joints_rad");
  if (joints) {
    GRASPKIT_CHECK_DATA(robot.has_value(), where,
                        " gives joints_rad but no robot is named (\"robot\": \"ur5\" or "
                        "\"ur5e\")");
    out.joints = JointVector(joints->data());
    out.X_BF = ForwardKinematics(*robot, *out.joints);
  }
  if (position) {
    Eigen::Isometry3d X_BF = Eigen::Isometry3d::Identity();
    X_BF.linear() = *rotation;
    X_BF.translation() = Eigen::Vector3d((*position)[0], (*position)[1], (*position)[2]);
    if (joints) {
      const PoseDifference d = DifferenceBetween(X_BF, out.X_BF);
      GRASPKIT_CHECK_DATA(
          d.translation_mm <= 1000.0 * kPoseJointsToleranceM && d.rotation_deg <= kPoseJointsToleranceDeg,
          where, ": the pose disagrees with the forward kinematics of joints_rad (", robot->name(), ") by ",
          d.translation_mm, " mm and ", d.rotation_deg,
          " deg (tolerance 1 mm, 0.1 deg); is it the tool centre point instead of the flange?");
    }
    out.X_BF = X_BF;
  }
  return out;
}

}  // namespace

std::vector<RobotPoseView> RobotPosesFromJson(const nlohmann::json& j,
                                              const std::optional<std::string>& robot_override) {
  std::optional<RobotModel> robot;
  if (robot_override) robot = RobotModel::FromName(*robot_override);
  ObjectReader r(j, "robot poses");
  std::string name;
  if (r.Read("robot", name, ObjectReader::kOptional) && !robot) {
    robot = config::AsEnum(j.at("robot"), r.Where("robot"), RobotModel::FromName);
  }
  const nlohmann::json* views = r.Find("views");
  r.Finish();
  GRASPKIT_CHECK_DATA(views->is_array(), r.Where("views"), " must be an array of views, got ",
                      config::Summarize(*views));
  GRASPKIT_CHECK_DATA(!views->empty(), r.Where("views"), " holds no views");
  std::vector<RobotPoseView> out;
  std::set<std::string> images;
  for (size_t i = 0; i < views->size(); ++i) {
    out.push_back(ReadView((*views)[i], i, robot));
    GRASPKIT_CHECK_DATA(images.insert(out.back().image).second, "robot poses: views[", i, "]: image ",
                        QuoteForMessage(out.back().image), " is listed twice");
  }
  return out;
}

nlohmann::json RobotPosesToJson(const std::vector<RobotPoseView>& views, const std::string& robot) {
  nlohmann::json list = nlohmann::json::array();
  for (const RobotPoseView& v : views) {
    const Eigen::AngleAxisd a(v.X_BF.linear());
    const Eigen::Vector3d rv = a.angle() * a.axis();
    const Eigen::Vector3d& p = v.X_BF.translation();
    nlohmann::json view = {{"image", v.image},
                           {"position_m", {p.x(), p.y(), p.z()}},
                           {"rotation_vector_rad", {rv.x(), rv.y(), rv.z()}}};
    if (v.joints) view["joints_rad"] = std::vector<double>(v.joints->data(), v.joints->data() + 6);
    list.push_back(std::move(view));
  }
  nlohmann::json j = nlohmann::json::object();
  if (!robot.empty()) j["robot"] = robot;
  j["views"] = std::move(list);
  return j;
}

}  // namespace graspkit::calibration
