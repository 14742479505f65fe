// The compiled work cell at run time (scene.h): MuJoCo's handlers and compilation, the Scene's
// ids, the objects' poses, the arm and gripper servos, stepping and the platform's wrench. Its
// MJCF is written in scene_xml.cpp.
#include "graspkit/sim/scene.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <memory>
#include <string>

#include "graspkit/core/error.h"
#include "graspkit/core/kinematics/analytic_ik.h"
#include "scene_internal.h"

namespace graspkit::sim {

using Eigen::Isometry3d;
using Eigen::Matrix3d;
using Eigen::Vector3d;

namespace internal {
namespace {

// MuJoCo's default error handler prints and calls exit(); a library must report instead.
// Throwing from mju_user_error is MuJoCo's documented way out for C++: the exception unwinds
// through its C frames (Scene.MujocoErrorsBecomeDataErrors checks that), and every MuJoCo object
// graspkit makes is held by an RAII owner, so nothing leaks.
[[noreturn]] void ThrowingError(const char* message) {
  throw DataError(std::string("MuJoCo error: ") + (message ? message : "(no message)"));
}

// Its default warning handler prints to stdout; the library must stay silent. The warnings are
// still counted in mjData::warning and reported by the trials.
void QuietWarning(const char*) {}

}  // namespace

void InstallMujocoHandlers() {
  // A function-local static: initialised once, thread-safe (C++11).
  static const bool installed = [] {
    mju_user_error = ThrowingError;
    mju_user_warning = QuietWarning;
    return true;
  }();
  (void)installed;
}

std::vector<Vector3d> CollisionMeshVertices(const mjModel* m, int body) {
  std::vector<Vector3d> p_OV;
  for (int g = 0; g < m->ngeom; ++g) {
    if (m->geom_bodyid[g] != body || m->geom_type[g] != mjGEOM_MESH) continue;
    if (m->geom_contype[g] == 0 && m->geom_conaffinity[g] == 0) continue;
    const int mesh = m->geom_dataid[g];
    const Eigen::Quaterniond q_OG(m->geom_quat[4 * g], m->geom_quat[4 * g + 1], m->geom_quat[4 * g + 2],
                                  m->geom_quat[4 * g + 3]);
    const Vector3d p_OG(m->geom_pos[3 * g], m->geom_pos[3 * g + 1], m->geom_pos[3 * g + 2]);
    for (int v = 0; v < m->mesh_vertnum[mesh]; ++v) {
      const float* p_GV = m->mesh_vert + 3 * (m->mesh_vertadr[mesh] + v);
      p_OV.push_back(p_OG + q_OG * Vector3d(p_GV[0], p_GV[1], p_GV[2]));
    }
  }
  return p_OV;
}

mjModel_* CompileXml(const std::string& xml) {
  InstallMujocoHandlers();
  // MuJoCo 2.2.2 parses files only: hand it the text through its virtual file system. The VFS
  // holds heap copies of its files: free them on every way out.
  struct VfsDeleter {
    void operator()(mjVFS* vfs) const {
      mj_deleteVFS(vfs);
      delete vfs;
    }
  };
  std::unique_ptr<mjVFS, VfsDeleter> vfs(new mjVFS);
  mj_defaultVFS(vfs.get());
  const char* kName = "graspkit_scene.xml";
  GRASPKIT_CHECK_DATA(mj_makeEmptyFileVFS(vfs.get(), kName, static_cast<int>(xml.size())) == 0,
                      "cannot stage the scene MJCF in MuJoCo's virtual file system");
  const int idx = mj_findFileVFS(vfs.get(), kName);
  std::memcpy(vfs->filedata[idx], xml.data(), xml.size());
  char error[1024] = "";
  mjModel* m = mj_loadXML(kName, vfs.get(), error, sizeof error);
  GRASPKIT_CHECK_DATA(m != nullptr, "MuJoCo rejected the scene: ", error);
  return m;
}

}  // namespace internal

namespace {

int RequireId(const mjModel* m, int type, const char* name, const char* what) {
  const int id = mj_name2id(m, type, name);
  GRASPKIT_CHECK_DATA(id >= 0, "the scene has no ", what, " named '", name, "'");
  return id;
}

Isometry3d Pose(const mjtNum* pos, const mjtNum* mat) {
  Isometry3d X = Isometry3d::Identity();
  X.translation() = Vector3d(pos[0], pos[1], pos[2]);
  X.linear() = Eigen::Map<const Eigen::Matrix<mjtNum, 3, 3, Eigen::RowMajor>>(mat);
  return X;
}

void CheckObjectIndex(int i, int n) {
  GRASPKIT_CHECK_ARG(i >= 0 && i < n, "object index ", i, " out of range (the scene has ", n, " objects)");
}

}  // namespace

void Scene::ModelDeleter::operator()(mjModel_* m) const { mj_deleteModel(m); }
void Scene::DataDeleter::operator()(mjData_* d) const { mj_deleteData(d); }

Scene::Scene(const SceneParams& params) : params_(params), robot_(params.robot) {
  params_.Validate();
  internal::InstallMujocoHandlers();
  if (params_.fidelity == SceneFidelity::kPrimitive) {
    xml_ = BuildSceneXml(params_);
    mj_.model.reset(internal::CompileXml(xml_));
  } else {
    params_.robot = RobotModel::Ur5e();
    xml_ = internal::BuildHighFidelityXml(params_, {});
    mj_.model.reset(internal::CompileXml(xml_));
    // YCB meshes keep the scan's origin: raise each object so that its lowest point rests on
    // the platform, then compile again.
    std::map<std::string, double> offsets;
    const mjModel* m = mj_.model.get();
    for (const ObjectPlacement& o : params_.objects) {
      if (!internal::HasModelFile(o.model)) continue;
      const std::vector<Vector3d> p_OV =
          internal::CollisionMeshVertices(m, mj_name2id(m, mjOBJ_BODY, o.model.name.c_str()));
      if (p_OV.empty()) continue;
      double z_min = p_OV[0].z();
      for (const Vector3d& p : p_OV) z_min = std::min(z_min, p.z());
      offsets[o.model.name] = -z_min;
    }
    if (!offsets.empty()) {
      xml_ = internal::BuildHighFidelityXml(params_, offsets);
      mj_.model.reset(internal::CompileXml(xml_));
    }
  }
  mj_.data.reset(mj_makeData(mj_.model.get()));
  GRASPKIT_CHECK_DATA(mj_.data != nullptr, "MuJoCo could not allocate the simulation data");
  Bind();

  const Vector3d cam = params_.platform.p_BP + Vector3d(params_.camera_offset_m.x(),
                                                        params_.camera_offset_m.y(), params_.camera_height_m);
  X_BC_.setIdentity();
  X_BC_.linear() = internal::CameraRotation(params_);
  X_BC_.translation() = cam;

  // Start: the tool 0.3 m above and beside the platform, pointing down, elbow up.
  Isometry3d X_BT = Isometry3d::Identity();
  X_BT.linear() << 0, 1, 0, 1, 0, 0, 0, 0, -1;
  X_BT.translation() = params_.platform.p_BP + Vector3d(-0.2, params_.platform.half_size_m.y() + 0.12, 0.3);
  const std::vector<JointVector> sols = AnalyticIk(robot_, X_BT);
  // Reachability depends on the arm and the whole cell, not on one field: a finding about the
  // scene, not a malformed value.
  GRASPKIT_CHECK_DATA(!sols.empty(), "the start pose above the platform at (", X_BT.translation().x(), ", ",
                      X_BT.translation().y(), ", ", X_BT.translation().z(), ") is out of reach of ",
                      robot_.name());
  double best = -1e9;
  for (const JointVector& q : sols) {
    const auto frames = LinkFrames(robot_, q);
    const double score = frames[2].translation().z() + frames[4].translation().z() - 0.01 * q.norm();
    if (score > best) {
      best = score;
      q_start_ = q;
    }
  }
  ResetArm(q_start_);
}

Scene::Mujoco::Mujoco(const Mujoco& o) {
  model.reset(mj_copyModel(nullptr, o.model.get()));
  GRASPKIT_CHECK_DATA(model != nullptr, "MuJoCo could not copy the model");
  data.reset(mj_copyData(nullptr, model.get(), o.data.get()));
  GRASPKIT_CHECK_DATA(data != nullptr, "MuJoCo could not copy the simulation data");
}

Scene::Scene(const Scene&) = default;

std::unique_ptr<Scene> Scene::Clone() const { return std::unique_ptr<Scene>(new Scene(*this)); }

Scene::~Scene() = default;
Scene::Scene(Scene&&) noexcept = default;
Scene& Scene::operator=(Scene&&) noexcept = default;

void Scene::Bind() {
  const mjModel* m = mj_.model.get();
  const bool hifi = params_.fidelity == SceneFidelity::kHighFidelity;
  for (int i = 0; i < 6; ++i) {
    const int j =
        RequireId(m, mjOBJ_JOINT, hifi ? internal::kUr5eJoints[i] : internal::kPrimitiveJoints[i], "joint");
    arm_qpos_[i] = m->jnt_qposadr[j];
    arm_dof_[i] = m->jnt_dofadr[j];
    arm_damping_[i] = m->dof_damping[arm_dof_[i]];
    arm_act_[i] = RequireId(m, mjOBJ_ACTUATOR,
                            hifi ? internal::kUr5eServos[i] : internal::kPrimitiveServos[i], "actuator");
  }
  if (hifi) {
    gripper_act_ = RequireId(m, mjOBJ_ACTUATOR, "rq_fingers_actuator", "actuator");
    flange_site_ = RequireId(m, mjOBJ_SITE, "attachment_site", "site");
    tcp_site_ = RequireId(m, mjOBJ_SITE, "tcp", "site");
  } else {
    const char* names[2] = {"finger_l", "finger_r"};
    for (int k = 0; k < 2; ++k) {
      finger_act_[k] = RequireId(m, mjOBJ_ACTUATOR, names[k], "actuator");
      finger_qpos_[k] = m->jnt_qposadr[RequireId(m, mjOBJ_JOINT, names[k], "joint")];
    }
    flange_site_ = RequireId(m, mjOBJ_SITE, "flange", "site");
    tcp_site_ = RequireId(m, mjOBJ_SITE, "tcp", "site");
  }
  if (hifi) {
    max_opening_m_ = 0.085;
    tcp_to_fingertip_m_ = 0.019;
    // The pad's first box (2f85.xml's pad_box1: half sizes along the jaw, the closing axis, the
    // approach).
    const int pad = RequireId(m, mjOBJ_BODY, "rq_right_pad", "body");
    GRASPKIT_CHECK_DATA(m->body_geomnum[pad] >= 1 && m->geom_type[m->body_geomadr[pad]] == mjGEOM_BOX,
                        "the 2F-85's pad body has no box geom (expected 2f85.xml's pad_box1)");
    const double* half = m->geom_size + 3 * m->body_geomadr[pad];
    jaw_width_m_ = 2 * half[0];
    finger_thickness_m_ = 2 * half[1];
  } else {
    max_opening_m_ = params_.gripper.max_opening_m;
    tcp_to_fingertip_m_ = params_.gripper.pad_length_m / 2;
    jaw_width_m_ = params_.gripper.jaw_m;
    finger_thickness_m_ = internal::kPadThickness + internal::kFingerThickness;
  }
  force_adr_ = m->sensor_adr[RequireId(m, mjOBJ_SENSOR, "platform_force", "sensor")];
  torque_adr_ = m->sensor_adr[RequireId(m, mjOBJ_SENSOR, "platform_torque", "sensor")];

  // The tool offset as compiled: the TCP site in DH frame 6 (the flange) at the model's
  // reference configuration.
  mj_forward(m, mj_.data.get());
  JointVector q_ref;
  for (int i = 0; i < 6; ++i) q_ref[i] = mj_.data->qpos[arm_qpos_[i]];
  const Isometry3d X_BF = LinkFrames(params_.robot, q_ref)[6];
  const Isometry3d X_BT = Pose(mj_.data->site_xpos + 3 * tcp_site_, mj_.data->site_xmat + 9 * tcp_site_);
  Isometry3d X_FT = X_BF.inverse() * X_BT;
  X_FT.linear() = Eigen::Quaterniond(X_FT.linear()).normalized().toRotationMatrix();
  robot_ = params_.robot.WithTool(X_FT);

  objects_.clear();
  object_of_body_.assign(m->nbody, -1);
  for (const ObjectPlacement& o : params_.objects) {
    ObjectInfo info;
    info.name = o.model.name;
    info.body = RequireId(m, mjOBJ_BODY, o.model.name.c_str(), "body");
    info.fixed = o.fixed;
    object_of_body_[info.body] = static_cast<int>(objects_.size());
    objects_.push_back(info);
  }
  for (int b = 1; b < m->nbody; ++b) {
    for (int a = b; a > 0 && object_of_body_[b] < 0; a = m->body_parentid[a]) {
      if (object_of_body_[a] >= 0) object_of_body_[b] = object_of_body_[a];
    }
  }
}

int Scene::FindObject(const std::string& name) const {
  std::string present;
  for (size_t i = 0; i < objects_.size(); ++i) {
    if (objects_[i].name == name) return static_cast<int>(i);
    present += (i ? ", " : "") + objects_[i].name;
  }
  throw std::invalid_argument("no object '" + name + "' in the scene (present: " +
                              (present.empty() ? std::string("none") : present) + ")");
}

const std::string& Scene::object_name(int i) const { return objects_.at(i).name; }
bool Scene::object_fixed(int i) const { return objects_.at(i).fixed; }
int Scene::object_body(int i) const { return objects_.at(i).body; }

Isometry3d Scene::ObjectPose(int i) const {
  const int b = object_body(i);
  return Pose(mj_.data->xpos + 3 * b, mj_.data->xmat + 9 * b);
}

Vector3d Scene::ObjectCom(int i) const {
  const int b = object_body(i);
  return Vector3d(mj_.data->xipos[3 * b], mj_.data->xipos[3 * b + 1], mj_.data->xipos[3 * b + 2]);
}

Vector3d Scene::ObjectLongAxis(int i) const {
  const int b = object_body(i);
  const Matrix3d R = Eigen::Map<const Eigen::Matrix<mjtNum, 3, 3, Eigen::RowMajor>>(mj_.data->ximat + 9 * b);
  std::array<int, 3> order{0, 1, 2};
  const mjtNum* I = mj_.model->body_inertia + 3 * b;
  std::sort(order.begin(), order.end(), [&](int a, int c) { return I[a] < I[c]; });
  for (int k : order) {
    Vector3d axis = R.col(k);
    axis.z() = 0;
    if (axis.norm() > 0.3) return axis.normalized();
  }
  return Vector3d::UnitX();
}

int Scene::ObjectOfGeom(int geom_id) const {
  if (geom_id < 0 || geom_id >= mj_.model->ngeom) return -1;
  return object_of_body_[mj_.model->geom_bodyid[geom_id]];
}

void Scene::SetObjectPose(int i, const Isometry3d& X_BO) {
  CheckObjectIndex(i, num_objects());
  GRASPKIT_CHECK_ARG(X_BO.matrix().allFinite(), "the pose of object '", object_name(i), "' must be finite");
  const mjModel* m = mj_.model.get();
  const int body = object_body(i);
  const int j = m->body_jntadr[body];
  GRASPKIT_CHECK_ARG(m->body_jntnum[body] == 1 && m->jnt_type[j] == mjJNT_FREE, "object '", object_name(i),
                     "' is fixed to the platform; only a free object can be moved");
  const int q = m->jnt_qposadr[j], v = m->jnt_dofadr[j];
  const Eigen::Quaterniond quat(X_BO.linear());
  for (int k = 0; k < 3; ++k) mj_.data->qpos[q + k] = X_BO.translation()[k];
  mj_.data->qpos[q + 3] = quat.w();
  mj_.data->qpos[q + 4] = quat.x();
  mj_.data->qpos[q + 5] = quat.y();
  mj_.data->qpos[q + 6] = quat.z();
  for (int k = 0; k < 6; ++k) mj_.data->qvel[v + k] = 0;
}

std::vector<Vector3d> Scene::ObjectMeshVertices(int i) const {
  CheckObjectIndex(i, num_objects());
  const mjModel* m = mj_.model.get();
  const mjData* d = mj_.data.get();
  const Isometry3d X_OB = ObjectPose(i).inverse();
  std::vector<Vector3d> p_OV;
  for (int g = 0; g < m->ngeom; ++g) {
    if (m->geom_type[g] != mjGEOM_MESH || ObjectOfGeom(g) != i) continue;
    const int mesh = m->geom_dataid[g];
    const Vector3d p_BG(d->geom_xpos[3 * g], d->geom_xpos[3 * g + 1], d->geom_xpos[3 * g + 2]);
    const Eigen::Map<const Eigen::Matrix<mjtNum, 3, 3, Eigen::RowMajor>> R_BG(d->geom_xmat + 9 * g);
    for (int k = 0; k < m->mesh_vertnum[mesh]; ++k) {
      const float* p_GV = m->mesh_vert + 3 * (m->mesh_vertadr[mesh] + k);
      p_OV.push_back(X_OB * (p_BG + R_BG * Vector3d(p_GV[0], p_GV[1], p_GV[2])));
    }
  }
  return p_OV;
}

JointVector Scene::ArmPositions() const {
  JointVector q;
  for (int i = 0; i < 6; ++i) q[i] = mj_.data->qpos[arm_qpos_[i]];
  return q;
}

void Scene::ResetArm(const JointVector& q) {
  GRASPKIT_CHECK_ARG(q.allFinite(), "arm configuration must be finite");
  for (int i = 0; i < 6; ++i) {
    mj_.data->qpos[arm_qpos_[i]] = q[i];
    mj_.data->qvel[arm_dof_[i]] = 0;
    mj_.data->ctrl[arm_act_[i]] = q[i];
  }
  q_hold_ = q;
  if (gripper_act_ >= 0) {
    finger_target_ = finger_goal_ = 0.0;
    mj_.data->ctrl[gripper_act_] = 0.0;
  } else {
    const double half = params_.gripper.max_opening_m / 2;
    for (int k = 0; k < 2; ++k) {
      mj_.data->qpos[finger_qpos_[k]] = half;
      mj_.data->ctrl[finger_act_[k]] = half;
    }
    finger_target_ = finger_goal_ = half;
  }
  mj_forward(mj_.model.get(), mj_.data.get());
}

Isometry3d Scene::ToolPose() const {
  return Pose(mj_.data->site_xpos + 3 * tcp_site_, mj_.data->site_xmat + 9 * tcp_site_);
}

void Scene::OpenGripper(double opening_m) {
  GRASPKIT_CHECK_ARG(std::isfinite(opening_m), "gripper opening must be finite, got ", opening_m);
  if (gripper_act_ >= 0) {
    // 2F-85: control 0 (open, 85 mm) .. 255 (closed); roughly linear in the opening.
    finger_goal_ = std::clamp(255.0 * (1.0 - opening_m / 0.085), 0.0, 255.0);
  } else {
    finger_goal_ = std::clamp(opening_m / 2, 0.0, params_.gripper.max_opening_m / 2);
  }
}

void Scene::CloseGripper() { finger_goal_ = gripper_act_ >= 0 ? 255.0 : -internal::kFingerOvershoot; }

double Scene::GripperOpening() const {
  if (gripper_act_ >= 0) {
    // The 2F-85's pads: distance between the two pad bodies along the closing axis.
    const int l = mj_name2id(mj_.model.get(), mjOBJ_BODY, "rq_left_pad");
    const int r = mj_name2id(mj_.model.get(), mjOBJ_BODY, "rq_right_pad");
    if (l < 0 || r < 0) return 0.0;
    const Eigen::Map<const Vector3d> pl(mj_.data->xpos + 3 * l), pr(mj_.data->xpos + 3 * r);
    const Vector3d x_T = ToolPose().linear().col(0);
    return std::abs((pl - pr).dot(x_T));
  }
  return mj_.data->qpos[finger_qpos_[0]] + mj_.data->qpos[finger_qpos_[1]];
}

void Scene::Step(const JointVector& q_des, const JointVector& qd_des) {
  mjModel* m = mj_.model.get();
  mjData* d = mj_.data.get();
  mj_step1(m, d);
  for (int i = 0; i < 6; ++i) {
    d->ctrl[arm_act_[i]] = q_des[i];
    d->qfrc_applied[arm_dof_[i]] = d->qfrc_bias[arm_dof_[i]] + arm_damping_[i] * qd_des[i];
  }
  q_hold_ = q_des;
  // The finger servo targets move towards their goal at a limited speed.
  const double rate = gripper_act_ >= 0 ? 255.0 / 0.085 : 1.0;
  const double max_step = params_.gripper.closing_speed_mps * rate * m->opt.timestep;
  finger_target_ += std::clamp(finger_goal_ - finger_target_, -max_step, max_step);
  if (gripper_act_ >= 0) {
    d->ctrl[gripper_act_] = finger_target_;
  } else {
    for (int k = 0; k < 2; ++k) d->ctrl[finger_act_[k]] = finger_target_;
  }
  mj_step2(m, d);
}

void Scene::Settle(double duration_s) {
  const int n = static_cast<int>(std::ceil(duration_s / timestep() - 1e-9));
  const JointVector q = q_hold_;
  for (int k = 0; k < n; ++k) Step(q, JointVector::Zero());
}

double Scene::time() const { return mj_.data->time; }

Wrench Scene::PlatformWrench() const {
  Wrench w;
  w.force_N = Eigen::Map<const Vector3d>(mj_.data->sensordata + force_adr_);
  w.torque_Nm = Eigen::Map<const Vector3d>(mj_.data->sensordata + torque_adr_);
  return w;
}

int Scene::WarningCount() const {
  int n = 0;
  for (int i = 0; i < mjNWARNING; ++i) n += mj_.data->warning[i].number;
  return n;
}

void Scene::Forward() { mj_forward(mj_.model.get(), mj_.data.get()); }

}  // namespace graspkit::sim
