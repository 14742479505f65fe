// The work cell's MJCF: SceneParams and its validation, the arm, the gripper, the camera, the
// platform and the objects written as one MuJoCo model (BuildSceneXml, scene.h). The compiled
// scene's runtime is in scene.cpp.
#include "graspkit/sim/scene.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <set>
#include <sstream>
#include <string>

#include "graspkit/core/angles.h"
#include "graspkit/core/error.h"
#include "graspkit/core/rotation.h"
#include "mjcf_writer.h"
#include "scene_internal.h"

namespace graspkit::sim {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using internal::Num;
using internal::kFingerOvershoot;
using internal::kFingerThickness;
using internal::kPadThickness;
using internal::Quat;
using internal::Vec;

// Gripper layout in the flange frame F (z out of the flange), metres.
constexpr double kMountLength = 0.02;
constexpr double kPalmHalfZ = 0.0125;
constexpr double kFingerBase = kMountLength + 2 * kPalmHalfZ;  // where the fingers hang from
constexpr double kFingerLength = 0.07;
constexpr double kPadSphere = 0.002;  // radius of the pad's contact spheres
constexpr int kPadRows = 5;           // the pad's contact grid is kPadRows × kPadRows

// Finger servo stiffness (the closing target's overshoot, kFingerOvershoot, is in
// scene_internal.h: the runtime closes to it).
constexpr double kFingerKp = 1500.0;

// Per-link masses (kg) of the real arms (UR's published inertial parameters), and capsule radii.
constexpr std::array<double, 6> kUr5Mass{3.7, 8.393, 2.275, 1.219, 1.219, 0.1879};
constexpr std::array<double, 6> kUr5eMass{3.761, 8.058, 2.846, 1.37, 1.3, 0.365};
constexpr std::array<double, 6> kLinkRadius{0.06, 0.054, 0.045, 0.04, 0.04, 0.035};

const std::set<std::string>& ReservedNames() {
  static const std::set<std::string> names{"world", "link1",    "link2",    "link3",    "link4", "link5",
                                           "link6", "finger_l", "finger_r", "platform", "base",  "floor"};
  return names;
}

std::string GeomXml(const std::string& name, const PrimitiveGeom& g, const std::string& extra) {
  std::ostringstream os;
  os << "<geom name=\"" << name << "\" type=\"" << MjcfTypeName(g.type) << "\"";
  if (g.type == PrimitiveType::kCapsule || g.type == PrimitiveType::kCylinder) {
    os << " size=\"" << Num(g.size.x()) << "\" fromto=\"" << Vec(g.from_O) << " " << Vec(g.to_O) << "\"";
  } else {
    if (g.type == PrimitiveType::kSphere) {
      os << " size=\"" << Num(g.size.x()) << "\"";
    } else {
      os << " size=\"" << Vec(g.size) << "\"";
    }
    os << " pos=\"" << Vec(g.p_O) << "\"";
    if (g.yaw != 0.0)
      os << " quat=\"" << Quat(Eigen::AngleAxisd(g.yaw, Vector3d::UnitZ()).toRotationMatrix()) << "\"";
  }
  os << " mass=\"" << Num(g.mass_kg) << "\" rgba=\"" << internal::Rgba(g.rgba) << "\"" << extra << "/>";
  return os.str();
}

void WriteObjectGeoms(std::ostringstream& os, const ObjectModel& m, const std::string& indent) {
  const std::string friction = " friction=\"" + Num(m.friction) + " 0.005 0.0001\" condim=\"4\"";
  for (size_t k = 0; k < m.geoms.size(); ++k) {
    os << indent << GeomXml(m.name + "_" + std::to_string(k), m.geoms[k], friction) << "\n";
  }
}

// One DH link as a body whose frame is DH frame i: at q = 0 it sits at
// X_{i−1,i} = Rz(θ_i) Tz(d_i) Tx(a_i) Rx(α_i) in its parent, and joint i turns it about z_{i−1}
// through the parent's origin, so MuJoCo's joint angle is the DH joint variable.
void WriteArm(std::ostringstream& os, const SceneParams& p, double tcp_z) {
  const RobotModel& robot = p.robot;
  const auto& masses = robot.name() == "ur5e" ? kUr5eMass : kUr5Mass;
  const std::array<double, 6> damping{150, 150, 150, 25, 25, 25};
  const std::array<double, 6> armature{0.5, 0.5, 0.5, 0.1, 0.1, 0.1};
  std::string indent = "    ";
  for (int i = 0; i < 6; ++i) {
    const DhRow& row = robot.dh()[i];
    const Matrix3d R = (Eigen::AngleAxisd(row.theta_offset, Vector3d::UnitZ()) *
                        Eigen::AngleAxisd(row.alpha, Vector3d::UnitX()))
                           .toRotationMatrix();
    const Vector3d t(row.a * std::cos(row.theta_offset), row.a * std::sin(row.theta_offset), row.d);
    const Vector3d o_prev = -R.transpose() * t;                 // origin of frame i−1 in frame i
    const Vector3d z_prev = R.transpose() * Vector3d::UnitZ();  // joint axis in frame i
    const Vector3d corner = o_prev + row.d * z_prev;            // after the d offset, before the a offset
    const double r = kLinkRadius[i];
    const std::string n = std::to_string(i + 1);
    os << indent << "<body name=\"link" << n << "\" pos=\"" << Vec(t) << "\" quat=\"" << Quat(R) << "\">\n";
    const std::string in = indent + "  ";
    os << in << "<joint name=\"joint" << n << "\" pos=\"" << Vec(o_prev) << "\" axis=\"" << Vec(z_prev)
       << "\" range=\"" << Num(robot.lower_limits()[i]) << " " << Num(robot.upper_limits()[i])
       << "\" damping=\"" << Num(damping[i]) << "\" armature=\"" << Num(armature[i]) << "\"/>\n";
    // The mass goes to the housing of joint i and to the link's segments by length.
    const double len = std::abs(row.d) + std::abs(row.a);
    const double housing_half = i < 3 ? 0.065 : 0.05;
    const double m_housing = masses[i] * (len > 1e-6 ? 0.35 : 1.0);
    const double m_segments = masses[i] - m_housing;
    os << in << "<geom class=\"arm\" name=\"link" << n << "_housing\" type=\"cylinder\" size=\""
       << Num(r + 0.005) << "\" fromto=\"" << Vec(o_prev - housing_half * z_prev) << " "
       << Vec(o_prev + housing_half * z_prev) << "\" mass=\"" << Num(m_housing) << "\" material=\""
       << (i % 2 ? "ur_blue" : "ur_grey") << "\"/>\n";
    if (std::abs(row.d) > 1e-6) {
      os << in << "<geom class=\"arm\" name=\"link" << n << "_d\" type=\"capsule\" size=\"" << Num(r)
         << "\" fromto=\"" << Vec(o_prev) << " " << Vec(corner) << "\" mass=\""
         << Num(m_segments * std::abs(row.d) / len) << "\" material=\"ur_grey\"/>\n";
    }
    if (std::abs(row.a) > 1e-6) {
      os << in << "<geom class=\"arm\" name=\"link" << n << "_a\" type=\"capsule\" size=\"" << Num(r)
         << "\" fromto=\"" << Vec(corner) << " " << Vec(Vector3d::Zero()) << "\" mass=\""
         << Num(m_segments * std::abs(row.a) / len) << "\" material=\"ur_grey\"/>\n";
    }
    indent = in;
  }
  // The gripper on the flange (frame 6).
  const GripperParams& g = p.gripper;
  const double half_open = g.max_opening_m / 2;
  const std::string in = indent;
  os << in << "<site name=\"flange\" pos=\"0 0 0\" size=\"0.005\" rgba=\"1 0 0 1\" group=\"4\"/>\n";
  os << in << "<site name=\"tcp\" pos=\"0 0 " << Num(tcp_z)
     << "\" size=\"0.005\" rgba=\"0 1 0 1\" group=\"4\"/>\n";
  os << in << "<geom name=\"gripper_mount\" type=\"cylinder\" size=\"0.035\" fromto=\"0 0 0 0 0 "
     << Num(kMountLength) << "\" mass=\"0.15\" material=\"gripper_dark\"/>\n";
  os << in << "<geom name=\"gripper_palm\" type=\"box\" size=\""
     << Vec({half_open + kPadThickness + kFingerThickness + 0.008, g.jaw_m / 2 + 0.01, kPalmHalfZ})
     << "\" pos=\"0 0 " << Num(kMountLength + kPalmHalfZ) << "\" mass=\"0.45\" material=\"gripper_dark\"/>\n";
  for (int side = 0; side < 2; ++side) {
    const double s = side == 0 ? 1.0 : -1.0;
    const std::string name = side == 0 ? "finger_l" : "finger_r";
    os << in << "<body name=\"" << name << "\" pos=\"0 0 " << Num(kFingerBase) << "\">\n";
    os << in << "  <joint name=\"" << name << "\" type=\"slide\" axis=\"" << Num(s) << " 0 0\" range=\"0 "
       << Num(half_open) << "\" damping=\"20\" armature=\"0.01\"/>\n";
    os << in << "  <geom name=\"" << name << "_body\" type=\"box\" size=\""
       << Vec({kFingerThickness / 2, g.jaw_m / 2 + 0.001, kFingerLength / 2}) << "\" pos=\""
       << Vec({s * (kPadThickness + kFingerThickness / 2), 0, kFingerLength / 2}) << "\" mass=\"0.06\" "
       << "material=\"gripper_grey\"/>\n";
    // The pad: a visual plate and a grid of small spheres that touch. Spheres give every
    // contact point explicitly, so a symmetric grasp gets symmetric contacts (MuJoCo's box-box
    // collider can drop a corner of a face-face contact, which leaves a spurious torque).
    os << in << "  <geom name=\"" << name << "_pad\" type=\"box\" contype=\"0\" conaffinity=\"0\" size=\""
       << Vec({kPadThickness / 2, g.jaw_m / 2, g.pad_length_m / 2}) << "\" pos=\""
       << Vec({s * kPadThickness / 2, 0, kFingerLength - g.pad_length_m / 2})
       << "\" mass=\"0.005\" material=\"pad\"/>\n";
    for (int iy = 0; iy < kPadRows; ++iy) {
      for (int iz = 0; iz < kPadRows; ++iz) {
        const double y = (g.jaw_m / 2 - kPadSphere) * (2.0 * iy / (kPadRows - 1) - 1.0);
        const double z = kFingerLength - g.pad_length_m + kPadSphere +
                         (g.pad_length_m - 2 * kPadSphere) * iz / (kPadRows - 1.0);
        os << in << "  <geom name=\"" << name << "_pad_" << iy << "_" << iz
           << "\" class=\"pad\" type=\"sphere\" size=\"" << Num(kPadSphere) << "\" pos=\""
           << Vec({s * kPadSphere, y, z}) << "\" mass=\"0.0002\"/>\n";
      }
    }
    os << in << "</body>\n";
  }
  if (p.board) internal::WriteHeldBoard(os, *p.board, in);
  for (int i = 6; i >= 1; --i) {
    indent.resize(indent.size() - 2);
    os << indent << "</body>\n";
  }
}

}  // namespace

namespace internal {

double TcpOffset(const GripperParams& g) { return kFingerBase + kFingerLength - g.pad_length_m / 2; }

}  // namespace internal

namespace {

void WriteArmServos(std::ostringstream& os) {
  const std::array<double, 6> kp{4000, 4000, 4000, 800, 800, 800};
  const std::array<double, 6> torque_limit{150, 150, 150, 28, 28, 28};
  for (int i = 0; i < 6; ++i) {
    const std::string n = std::to_string(i + 1);
    os << "    <position name=\"servo" << n << "\" joint=\"joint" << n << "\" kp=\"" << Num(kp[i])
       << "\" forcerange=\"" << Num(-torque_limit[i]) << " " << Num(torque_limit[i])
       << "\" ctrlrange=\"-7 7\"/>\n";
  }
}

}  // namespace

void SceneParams::Validate() const {
  camera.Validate();
  GRASPKIT_CHECK_ARG(std::abs(camera.fx - camera.fy) <= 1e-6 * camera.fx,
                     "the MuJoCo 2.2.2 renderer draws square pixels only: expected fx == fy, got fx=",
                     camera.fx, " fy=", camera.fy);
  GRASPKIT_CHECK_ARG(std::isfinite(camera_height_m) && camera_height_m > 0.1,
                     "camera height above the platform must be > 0.1 m, got ", camera_height_m);
  GRASPKIT_CHECK_ARG(camera_offset_m.allFinite(), "camera offset must be finite");
  GRASPKIT_CHECK_ARG(camera_rpy_rad.allFinite() && camera_rpy_rad.cwiseAbs().maxCoeff() <= 0.5,
                     "camera roll, pitch and yaw must be finite and within +-0.5 rad, got (",
                     camera_rpy_rad.x(), ", ", camera_rpy_rad.y(), ", ", camera_rpy_rad.z(), ")");
  auto unit = [](double v) { return std::isfinite(v) && v >= 0 && v <= 1; };
  GRASPKIT_CHECK_ARG(lighting.p_PL.allFinite() && lighting.p_PL.z() > 0.1,
                     "the top light must lie more than 0.1 m above the platform, got z=", lighting.p_PL.z());
  GRASPKIT_CHECK_ARG(
      unit(lighting.diffuse) && unit(lighting.headlight_ambient) && unit(lighting.headlight_diffuse),
      "light intensities must be in [0, 1], got diffuse ", lighting.diffuse, ", headlight ambient ",
      lighting.headlight_ambient, ", headlight diffuse ", lighting.headlight_diffuse);
  GRASPKIT_CHECK_ARG(std::all_of(platform.rgba.begin(), platform.rgba.end(), unit),
                     "platform colour components must be in [0, 1]");
  GRASPKIT_CHECK_ARG(platform.p_BP.allFinite(), "platform position must be finite");
  GRASPKIT_CHECK_ARG(platform.half_size_m.allFinite() && platform.half_size_m.minCoeff() > 0,
                     "platform half sizes must be > 0, got (", platform.half_size_m.x(), ", ",
                     platform.half_size_m.y(), ")");
  GRASPKIT_CHECK_ARG(std::isfinite(platform.thickness_m) && platform.thickness_m > 0,
                     "platform thickness must be > 0, got ", platform.thickness_m);
  GRASPKIT_CHECK_ARG(
      platform.p_BP.z() > platform.thickness_m,
      "the platform top must lie above the floor plus its thickness, got z=", platform.p_BP.z());
  GRASPKIT_CHECK_ARG(std::isfinite(platform.friction) && platform.friction > 0,
                     "platform friction must be > 0, got ", platform.friction);
  GRASPKIT_CHECK_ARG(
      std::isfinite(gripper.max_opening_m) && gripper.max_opening_m > 0.02 && gripper.max_opening_m <= 0.2,
      "gripper max opening must be in (0.02, 0.2] m, got ", gripper.max_opening_m);
  GRASPKIT_CHECK_ARG(std::isfinite(gripper.grip_force_n) && gripper.grip_force_n > 0,
                     "gripper grip force must be > 0, got ", gripper.grip_force_n);
  GRASPKIT_CHECK_ARG(std::isfinite(gripper.pad_friction) && gripper.pad_friction > 0,
                     "gripper pad friction must be > 0, got ", gripper.pad_friction);
  GRASPKIT_CHECK_ARG(std::isfinite(gripper.jaw_m) && gripper.jaw_m > 0.005 && gripper.jaw_m < 0.1,
                     "gripper jaw size must be in (0.005, 0.1) m, got ", gripper.jaw_m);
  GRASPKIT_CHECK_ARG(std::isfinite(gripper.pad_length_m) && gripper.pad_length_m > 0.005 &&
                         gripper.pad_length_m <= kFingerLength - 0.01,
                     "gripper pad length must be in (0.005, ", kFingerLength - 0.01, "] m, got ",
                     gripper.pad_length_m);
  GRASPKIT_CHECK_ARG(std::isfinite(timestep_s) && timestep_s > 0 && timestep_s <= 0.01,
                     "timestep must be in (0, 0.01] s, got ", timestep_s);
  if (board) {
    board->Validate();
    GRASPKIT_CHECK_ARG(fidelity == SceneFidelity::kPrimitive,
                       "the held chessboard is built for the primitive cell only");
  }
  if (fidelity == SceneFidelity::kHighFidelity) {
    GRASPKIT_CHECK_ARG(!asset_dir.empty(),
                       "high-fidelity scene needs the asset folder (shared/assets/mujoco)");
  }
  std::set<std::string> seen;
  for (const ObjectPlacement& o : objects) {
    o.model.Validate();
    GRASPKIT_CHECK_ARG(!ReservedNames().count(o.model.name), "object name '", o.model.name,
                       "' is reserved for a part of the scene");
    GRASPKIT_CHECK_ARG(seen.insert(o.model.name).second, "object '", o.model.name, "' is placed twice");
    GRASPKIT_CHECK_ARG(o.model.mjcf.empty() || fidelity == SceneFidelity::kHighFidelity, "object '", o.model.name,
                       "' is a model file (", o.model.mjcf.string(), "): it needs the high-fidelity cell");
    GRASPKIT_CHECK_ARG(std::isfinite(o.x_m) && std::isfinite(o.y_m) && std::isfinite(o.yaw_rad), "object '",
                       o.model.name, "' placement is not finite");
    GRASPKIT_CHECK_ARG(
        std::abs(o.x_m) < platform.half_size_m.x() && std::abs(o.y_m) < platform.half_size_m.y(), "object '",
        o.model.name, "' at (", o.x_m, ", ", o.y_m, ") m lies off the platform (half size ",
        platform.half_size_m.x(), " x ", platform.half_size_m.y(), " m)");
  }
}

ObjectModel CellObject(const SceneParams& cell, const std::string& name) {
  if (const ObjectModel* m = cell.object_set.Find(name)) return *m;
  if (!cell.object_set.empty()) {
    GRASPKIT_CHECK_ARG(false, "object '", name, "' is not in the set ", cell.object_set.dir.string(), " (",
                       cell.object_set.objects.size(), " objects, e.g. ", cell.object_set.objects.front().name, ")");
  }
  return BuiltinObject(name);
}

SceneParams CellSceneParams(const CellSpec& spec) {
  SceneParams p;
  p.robot = RobotModel::FromName(spec.robot);
  if (!spec.assets.empty()) {
    p.fidelity = SceneFidelity::kHighFidelity;
    p.asset_dir = spec.assets;
  }
  if (!spec.object_set.dir.empty()) p.object_set = LoadObjectSet(spec.object_set);
  return p;
}

void DrawCellLooks(SceneParams& cell, const std::function<double(double lo, double hi)>& uniform) {
  const double grey = uniform(0.55, 0.9);
  cell.platform.rgba = {grey + uniform(-0.05, 0.05), grey + uniform(-0.05, 0.05), grey + uniform(-0.05, 0.05), 1.0};
  // One draw a statement: the arguments of a call are evaluated in no fixed order (GCC goes right to
  // left, clang left to right). Height, then y, then x is the order GCC gave the looks measured so far.
  const double light_z = uniform(1.0, 2.0);
  const double light_y = uniform(-0.4, 0.4);
  const double light_x = uniform(-0.4, 0.4);
  cell.lighting.p_PL = Vector3d(light_x, light_y, light_z);
  cell.lighting.diffuse = uniform(0.2, 0.5);
  cell.lighting.headlight_ambient = uniform(0.15, 0.4);
  cell.lighting.headlight_diffuse = uniform(0.15, 0.4);
}

std::vector<std::string> CellObjectNames(const SceneParams& cell, const std::string& spec) {
  if (cell.object_set.empty()) return ObjectNamesFromSpec(spec);
  if (spec == "all" || spec == "fit") return cell.object_set.names();
  std::vector<std::string> names;
  std::stringstream ss(spec);
  for (std::string n; std::getline(ss, n, ',');) {
    GRASPKIT_CHECK_ARG(!n.empty(), "empty object name in '", spec, "'");
    names.push_back(CellObject(cell, n).name);
  }
  GRASPKIT_CHECK_ARG(!names.empty(), "expected all or NAME,NAME,..., got ''");
  return names;
}

namespace internal {

Matrix3d CameraRotation(const SceneParams& p) {
  // Looking straight down: image x = x_B, image y = −y_B, optical axis −z_B.
  const Matrix3d down = Vector3d(1, -1, -1).asDiagonal();
  const Vector3d& rpy = p.camera_rpy_rad;
  return rpy.isZero(0.0) ? down : Matrix3d(down * RotationFromRpy(rpy.x(), rpy.y(), rpy.z()));
}

void WriteHeader(std::ostringstream& os, const SceneParams& p) {
  const Vector3d P = p.platform.p_BP;
  const CameraIntrinsics& K = p.camera;
  os << "<mujoco model=\"graspkit_cell\">\n";
  os << "  <compiler angle=\"radian\" autolimits=\"true\" inertiafromgeom=\"true\"/>\n";
  os << "  <option timestep=\"" << Num(p.timestep_s)
     << "\" integrator=\"Euler\" cone=\"elliptic\" impratio=\"10\" iterations=\"50\" tolerance=\"1e-10\"/>\n";
  os << "  <size njmax=\"600\" nconmax=\"200\" nstack=\"1000000\"/>\n";
  // Calibration views are antialiased (8 samples), as a real lens and sensor blur an edge: with
  // hard pixel edges the corners come out 0.27 px RMS from the truth and the principal point
  // 3 px off; antialiased, 0.09 px. The other scenes keep the renders the detector was run on.
  os << "  <visual>\n    <global offwidth=\"" << K.width << "\" offheight=\"" << K.height << "\"/>\n"
     << "    <quality offsamples=\"" << (p.board ? 8 : 0) << "\" shadowsize=\"2048\"/>\n"
     << "    <map znear=\"0.01\" zfar=\"10\"/>\n"
     << "    <headlight ambient=\"" << Vec(Vector3d::Constant(p.lighting.headlight_ambient))
     << "\" diffuse=\"" << Vec(Vector3d::Constant(p.lighting.headlight_diffuse))
     << "\" specular=\"0.1 0.1 0.1\"/>\n"
     << "  </visual>\n";
  os << "  <statistic extent=\"1\" center=\"" << Vec({P.x() / 2, P.y() / 2, 0.3}) << "\"/>\n";
}

void WriteCellAssets(std::ostringstream& os, const SceneParams& p) {
  os << "    <texture name=\"grid\" type=\"2d\" builtin=\"checker\" rgb1=\"0.32 0.34 0.36\" rgb2=\"0.28 0.3 "
        "0.32\""
        " width=\"256\" height=\"256\"/>\n"
     << "    <material name=\"floor\" texture=\"grid\" texrepeat=\"8 8\"/>\n"
     << "    <material name=\"platform\" rgba=\"" << internal::Rgba(p.platform.rgba) << "\"/>\n";
}

void WriteCellWorld(std::ostringstream& os, const SceneParams& p) {
  const Vector3d P = p.platform.p_BP;
  const CameraIntrinsics& K = p.camera;
  const Vector3d cam = P + Vector3d(p.camera_offset_m.x(), p.camera_offset_m.y(), p.camera_height_m);
  const double fovy_deg = RadToDeg(2.0 * std::atan(K.height / (2.0 * K.fy)));
  os << "    <geom name=\"floor\" type=\"plane\" size=\"2 2 0.1\" material=\"floor\"/>\n";
  const Vector3d light_dir = -p.lighting.p_PL.normalized();  // at the platform's centre
  os << "    <light name=\"top\" pos=\"" << Vec(P + p.lighting.p_PL) << "\" dir=\"" << Vec(light_dir)
     << "\" diffuse=\"" << Vec(Vector3d::Constant(p.lighting.diffuse)) << "\" castshadow=\"false\"/>\n";
  // MuJoCo's camera looks along its −z with y up: its frame is C's turned by π about x, so
  // looking straight down (identity) puts image x along x_B and image up along y_B.
  const Matrix3d R_BC = internal::CameraRotation(p);
  os << "    <camera name=\"overhead\" pos=\"" << Vec(cam) << "\" quat=\""
     << Quat(R_BC * Vector3d(1, -1, -1).asDiagonal()) << "\" fovy=\"" << Num(fovy_deg) << "\"/>\n";
  const double bottom = P.z() - p.platform.thickness_m;
  os << "    <geom name=\"pedestal\" contype=\"0\" conaffinity=\"0\" type=\"cylinder\" size=\"0.03\" "
        "fromto=\""
     << Vec({P.x(), P.y(), 0}) << " " << Vec({P.x(), P.y(), bottom - 0.01})
     << "\" rgba=\"0.2 0.2 0.2 1\"/>\n";
  os << "    <geom name=\"ft_sensor_body\" contype=\"0\" conaffinity=\"0\" type=\"cylinder\" size=\"0.045\" "
        "fromto=\""
     << Vec({P.x(), P.y(), bottom - 0.01}) << " " << Vec({P.x(), P.y(), bottom})
     << "\" rgba=\"0.6 0.6 0.62 1\"/>\n";
}

void WritePrimitiveObject(std::ostringstream& os, const ObjectPlacement& o, const std::string& indent) {
  WriteObjectGeoms(os, o.model, indent);
}

void WritePlatformAndObjects(std::ostringstream& os, const SceneParams& p, const ObjectWriter& write_object,
                             const std::map<std::string, double>& z_offsets) {
  const Vector3d P = p.platform.p_BP;
  const double bottom = P.z() - p.platform.thickness_m;
  auto z_offset = [&](const std::string& name) {
    const auto it = z_offsets.find(name);
    return it == z_offsets.end() ? 0.0 : it->second;
  };
  // The platform: welded to the world through the sensor site at its underside centre.
  os << "    <body name=\"platform\" pos=\"" << Vec({P.x(), P.y(), bottom}) << "\">\n";
  os << "      <site name=\"ft_site\" pos=\"0 0 0\" size=\"0.01\" group=\"4\"/>\n";
  os << "      <geom name=\"platform\" type=\"box\" size=\""
     << Vec({p.platform.half_size_m.x(), p.platform.half_size_m.y(), p.platform.thickness_m / 2})
     << "\" pos=\"0 0 " << Num(p.platform.thickness_m / 2) << "\" friction=\"" << Num(p.platform.friction)
     << " 0.005 0.0001\" mass=\"2\" material=\"platform\"/>\n";
  for (const ObjectPlacement& o : p.objects) {
    if (!o.fixed) continue;
    os << "      <body name=\"" << o.model.name << "\" pos=\""
       << Vec({o.x_m, o.y_m, p.platform.thickness_m + z_offset(o.model.name)}) << "\" quat=\""
       << Quat(Eigen::AngleAxisd(o.yaw_rad, Vector3d::UnitZ()).toRotationMatrix()) << "\">\n";
    write_object(os, o, "        ");
    os << "      </body>\n";
  }
  os << "    </body>\n";
  for (const ObjectPlacement& o : p.objects) {
    if (o.fixed) continue;
    os << "    <body name=\"" << o.model.name << "\" pos=\""
       << Vec({P.x() + o.x_m, P.y() + o.y_m, P.z() + 0.0005 + z_offset(o.model.name)}) << "\" quat=\""
       << Quat(Eigen::AngleAxisd(o.yaw_rad, Vector3d::UnitZ()).toRotationMatrix()) << "\">\n";
    os << "      <freejoint name=\"" << o.model.name << "_free\"/>\n";
    write_object(os, o, "      ");
    os << "    </body>\n";
  }
}

void WriteSensors(std::ostringstream& os) {
  os << "  <sensor>\n    <force name=\"platform_force\" site=\"ft_site\"/>\n"
     << "    <torque name=\"platform_torque\" site=\"ft_site\"/>\n  </sensor>\n";
}

}  // namespace internal

std::string DescribeCell(const SceneParams& p) {
  if (p.fidelity == SceneFidelity::kHighFidelity) {
    return "Menagerie UR5e + Robotiq 2F-85 + " +
           (p.object_set.empty() ? std::string("YCB objects") : "the objects of " + p.object_set.dir.string());
  }
  return (p.robot.name() == "ur5e" ? std::string("UR5e") : std::string("UR5")) + " (DH capsules) + two-finger gripper";
}

std::string BuildSceneXml(const SceneParams& p) {
  p.Validate();
  std::ostringstream os;
  internal::WriteHeader(os, p);
  os << "  <default>\n"
     << "    <geom contype=\"1\" conaffinity=\"1\" condim=\"3\" friction=\"0.8 0.005 0.0001\"/>\n"
     << "    <default class=\"arm\"><geom contype=\"0\" conaffinity=\"0\"/></default>\n"
     << "    <default class=\"pad\"><geom condim=\"4\" friction=\"" << Num(p.gripper.pad_friction)
     << " 0.01 0.0001\" solref=\"0.01 1\" solimp=\"0.95 0.99 0.001\" group=\"3\"/></default>\n"
     << "  </default>\n";
  os << "  <asset>\n";
  internal::WriteCellAssets(os, p);
  os << "    <material name=\"ur_grey\" rgba=\"0.78 0.78 0.8 1\" specular=\"0.4\"/>\n"
     << "    <material name=\"ur_blue\" rgba=\"0.35 0.55 0.75 1\" specular=\"0.4\"/>\n"
     << "    <material name=\"gripper_dark\" rgba=\"0.12 0.12 0.13 1\"/>\n"
     << "    <material name=\"gripper_grey\" rgba=\"0.5 0.5 0.52 1\"/>\n"
     << "    <material name=\"pad\" rgba=\"0.05 0.05 0.05 1\"/>\n";
  if (p.board) internal::WriteBoardMaterials(os);
  os << "  </asset>\n";
  os << "  <worldbody>\n";
  internal::WriteCellWorld(os, p);
  os << "    <geom name=\"base\" class=\"arm\" type=\"cylinder\" size=\"0.075\" fromto=\"0 0 0 0 0 0.04\""
        " material=\"ur_grey\"/>\n";
  WriteArm(os, p, internal::TcpOffset(p.gripper));
  internal::WritePlatformAndObjects(os, p, internal::WritePrimitiveObject, {});
  os << "  </worldbody>\n";
  os << "  <contact><exclude body1=\"finger_l\" body2=\"finger_r\"/></contact>\n";
  os << "  <actuator>\n";
  WriteArmServos(os);
  for (const char* f : {"finger_l", "finger_r"}) {
    os << "    <position name=\"" << f << "\" joint=\"" << f << "\" kp=\"" << Num(kFingerKp)
       << "\" forcerange=\"" << Num(-p.gripper.grip_force_n) << " " << Num(p.gripper.grip_force_n)
       << "\" ctrlrange=\"" << Num(-kFingerOvershoot) << " " << Num(p.gripper.max_opening_m / 2) << "\"/>\n";
  }
  os << "  </actuator>\n";
  internal::WriteSensors(os);
  os << "</mujoco>\n";
  return os.str();
}

}  // namespace graspkit::sim
