#include "graspkit/pipeline/object_report.h"

#include <nlohmann/json.hpp>

#include "graspkit/config/json_config.h"
#include "graspkit/core/angles.h"
#include "graspkit/core/rotation.h"
#include "graspkit/core/text.h"

namespace graspkit {
namespace {

nlohmann::json Vec(const Eigen::VectorXd& v) { return std::vector<double>(v.data(), v.data() + v.size()); }

}  // namespace

nlohmann::json ObjectGraspToJson(const ObjectGrasp& o) {
  nlohmann::json j = {{"label", o.label},
                      {"status", ToString(o.status)},
                      {"reason", o.reason},
                      {"grasp", o.grasp ? GraspToJson(*o.grasp) : nlohmann::json(nullptr)},
                      {"score", o.grasp ? nlohmann::json(o.grasp->score) : nlohmann::json(nullptr)},
                      {"position_base_m", nullptr},
                      {"rpy_base_deg", nullptr},
                      {"opening_m", nullptr},
                      {"pre_grasp_joints_rad", nullptr},
                      {"joints_rad", nullptr}};
  if (o.pose) {
    const Eigen::Vector3d rpy = RpyFromRotation(o.pose->X_BG.linear());
    j["position_base_m"] = Vec(o.pose->X_BG.translation());
    j["rpy_base_deg"] = {RadToDeg(rpy.x()), RadToDeg(rpy.y()), RadToDeg(rpy.z())};
    j["opening_m"] = o.pose->opening_m;
  }
  if (o.plan && *o.plan) {
    j["pre_grasp_joints_rad"] = Vec(o.plan->q_pre);
    j["joints_rad"] = Vec(o.plan->q_grasp);
  }
  return j;
}

std::string FormatObjectGrasp(const ObjectGrasp& o) {
  std::string out;
  Appendf(&out, "object %d: %s", o.label, ToString(o.status));
  if (!o.reason.empty()) Appendf(&out, " (%s)", o.reason.c_str());
  Appendf(&out, "\n");
  if (o.pose) {
    const Eigen::Vector3d& p = o.pose->X_BG.translation();
    const Eigen::Vector3d rpy = RpyFromRotation(o.pose->X_BG.linear());
    Appendf(&out, "  p_BG (m) %.4f %.4f %.4f  rpy (deg) %.2f %.2f %.2f  opening %.4f m\n", p.x(), p.y(), p.z(),
                RadToDeg(rpy.x()), RadToDeg(rpy.y()), RadToDeg(rpy.z()), o.pose->opening_m);
  }
  if (o.plan && *o.plan) {
    Appendf(&out, "  joints (deg)");
    for (int i = 0; i < 6; ++i) Appendf(&out, " %.2f", RadToDeg(o.plan->q_grasp[i]));
    Appendf(&out, "\n");
  }
  return out;
}

}  // namespace graspkit
