#include "graspkit/sim/scene.h"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <string>

#include "graspkit/core/angles.h"
#include "graspkit/core/error.h"
#include "graspkit/core/kinematics/analytic_ik.h"
#include "graspkit/core/rotation.h"
#include "mjcf_writer.h"
#include "scene_internal.h"

namespace graspkit::sim {
namespace {

using Eigen::Isometry3d;
using Eigen::Matrix3d;
using Eigen::Vector3d;
using internal::Num;
using internal::Quat;
using internal::Vec;

// Gripper layout in the flange frame F (z out of the flange), metres.
constexpr double kMountLength = 0.02;
constexpr double kPalmHalfZ = 0.0125;
constexpr double kFingerBase = kMountLength + 2 * kPalmHalfZ;  // where the fingers hang from
constexpr double kFingerLength = 0.07;
constexpr double kPadThickness = 0.004;
constexpr double kFingerThickness = 0.01;
constexpr double kPadSphere = 0.002;  // radius of the pad's contact spheres
constexpr int kPadRows = 5;           // the pad's contact grid is kPadRows × kPadRows
// Finger servo: stiffness, and how far past "closed" the closing target lies, so that the
// force limit (not the stiffness) sets the grip force.
constexpr double kFingerKp = 1500.0;
constexpr double kFingerOvershoot = 0.03;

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
    GRASPKIT_CHECK_ARG(std::isfinite(o.x_m) && std::isfinite(o.y_m) && std::isfinite(o.yaw_rad), "object '",
                       o.model.name, "' placement is not finite");
    GRASPKIT_CHECK_ARG(
        std::abs(o.x_m) < platform.half_size_m.x() && std::abs(o.y_m) < platform.half_size_m.y(), "object '",
        o.model.name, "' at (", o.x_m, ", ", o.y_m, ") m lies off the platform (half size ",
        platform.half_size_m.x(), " x ", platform.half_size_m.y(), " m)");
  }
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
  if (p.fidelity == SceneFidelity::kHighFidelity) return "Menagerie UR5e + Robotiq 2F-85 + YCB objects";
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

// ---------------------------------------------------------------------------------------------
// Scene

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
    model_.reset(internal::CompileXml(xml_));
  } else {
    params_.robot = RobotModel::Ur5e();
    xml_ = internal::BuildHighFidelityXml(params_, {});
    model_.reset(internal::CompileXml(xml_));
    // YCB meshes keep the scan's origin: raise each object so that its lowest point rests on
    // the platform, then compile again.
    std::map<std::string, double> offsets;
    const mjModel* m = model_.get();
    for (const ObjectPlacement& o : params_.objects) {
      if (!internal::HasHighFidelityModel(o.model.name)) continue;
      const int b = mj_name2id(m, mjOBJ_BODY, o.model.name.c_str());
      double z_min = 1e9;
      for (int g = 0; g < m->ngeom; ++g) {
        if (m->geom_bodyid[g] != b || m->geom_type[g] != mjGEOM_MESH || m->geom_contype[g] == 0) continue;
        const int mesh = m->geom_dataid[g];
        Eigen::Quaterniond q(m->geom_quat[4 * g], m->geom_quat[4 * g + 1], m->geom_quat[4 * g + 2],
                             m->geom_quat[4 * g + 3]);
        const Vector3d pos(m->geom_pos[3 * g], m->geom_pos[3 * g + 1], m->geom_pos[3 * g + 2]);
        for (int v = 0; v < m->mesh_vertnum[mesh]; ++v) {
          const float* p = m->mesh_vert + 3 * (m->mesh_vertadr[mesh] + v);
          z_min = std::min(z_min, (pos + q * Vector3d(p[0], p[1], p[2])).z());
        }
      }
      if (z_min < 1e8) offsets[o.model.name] = -z_min;
    }
    if (!offsets.empty()) {
      xml_ = internal::BuildHighFidelityXml(params_, offsets);
      model_.reset(internal::CompileXml(xml_));
    }
  }
  data_.reset(mj_makeData(model_.get()));
  GRASPKIT_CHECK_DATA(data_ != nullptr, "MuJoCo could not allocate the simulation data");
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

Scene::~Scene() = default;
Scene::Scene(Scene&&) noexcept = default;
Scene& Scene::operator=(Scene&&) noexcept = default;

void Scene::Bind() {
  const mjModel* m = model_.get();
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
  } else {
    max_opening_m_ = params_.gripper.max_opening_m;
    tcp_to_fingertip_m_ = params_.gripper.pad_length_m / 2;
  }
  force_adr_ = m->sensor_adr[RequireId(m, mjOBJ_SENSOR, "platform_force", "sensor")];
  torque_adr_ = m->sensor_adr[RequireId(m, mjOBJ_SENSOR, "platform_torque", "sensor")];

  // The tool offset as compiled: the TCP site in DH frame 6 (the flange) at the model's
  // reference configuration.
  mj_forward(m, data_.get());
  JointVector q_ref;
  for (int i = 0; i < 6; ++i) q_ref[i] = data_->qpos[arm_qpos_[i]];
  const Isometry3d X_BF = LinkFrames(params_.robot, q_ref)[6];
  const Isometry3d X_BT = Pose(data_->site_xpos + 3 * tcp_site_, data_->site_xmat + 9 * tcp_site_);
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
  return Pose(data_->xpos + 3 * b, data_->xmat + 9 * b);
}

Vector3d Scene::ObjectCom(int i) const {
  const int b = object_body(i);
  return Vector3d(data_->xipos[3 * b], data_->xipos[3 * b + 1], data_->xipos[3 * b + 2]);
}

Vector3d Scene::ObjectLongAxis(int i) const {
  const int b = object_body(i);
  const Matrix3d R = Eigen::Map<const Eigen::Matrix<mjtNum, 3, 3, Eigen::RowMajor>>(data_->ximat + 9 * b);
  std::array<int, 3> order{0, 1, 2};
  const mjtNum* I = model_->body_inertia + 3 * b;
  std::sort(order.begin(), order.end(), [&](int a, int c) { return I[a] < I[c]; });
  for (int k : order) {
    Vector3d axis = R.col(k);
    axis.z() = 0;
    if (axis.norm() > 0.3) return axis.normalized();
  }
  return Vector3d::UnitX();
}

int Scene::ObjectOfGeom(int geom_id) const {
  if (geom_id < 0 || geom_id >= model_->ngeom) return -1;
  return object_of_body_[model_->geom_bodyid[geom_id]];
}

void Scene::SetObjectPose(int i, const Isometry3d& X_BO) {
  CheckObjectIndex(i, num_objects());
  GRASPKIT_CHECK_ARG(X_BO.matrix().allFinite(), "the pose of object '", object_name(i), "' must be finite");
  const mjModel* m = model_.get();
  const int body = object_body(i);
  const int j = m->body_jntadr[body];
  GRASPKIT_CHECK_ARG(m->body_jntnum[body] == 1 && m->jnt_type[j] == mjJNT_FREE, "object '", object_name(i),
                     "' is fixed to the platform; only a free object can be moved");
  const int q = m->jnt_qposadr[j], v = m->jnt_dofadr[j];
  const Eigen::Quaterniond quat(X_BO.linear());
  for (int k = 0; k < 3; ++k) data_->qpos[q + k] = X_BO.translation()[k];
  data_->qpos[q + 3] = quat.w();
  data_->qpos[q + 4] = quat.x();
  data_->qpos[q + 5] = quat.y();
  data_->qpos[q + 6] = quat.z();
  for (int k = 0; k < 6; ++k) data_->qvel[v + k] = 0;
}

std::vector<Vector3d> Scene::ObjectMeshVertices(int i) const {
  CheckObjectIndex(i, num_objects());
  const mjModel* m = model_.get();
  const mjData* d = data_.get();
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
  for (int i = 0; i < 6; ++i) q[i] = data_->qpos[arm_qpos_[i]];
  return q;
}

void Scene::ResetArm(const JointVector& q) {
  GRASPKIT_CHECK_ARG(q.allFinite(), "arm configuration must be finite");
  for (int i = 0; i < 6; ++i) {
    data_->qpos[arm_qpos_[i]] = q[i];
    data_->qvel[arm_dof_[i]] = 0;
    data_->ctrl[arm_act_[i]] = q[i];
  }
  q_hold_ = q;
  if (gripper_act_ >= 0) {
    finger_target_ = finger_goal_ = 0.0;
    data_->ctrl[gripper_act_] = 0.0;
  } else {
    const double half = params_.gripper.max_opening_m / 2;
    for (int k = 0; k < 2; ++k) {
      data_->qpos[finger_qpos_[k]] = half;
      data_->ctrl[finger_act_[k]] = half;
    }
    finger_target_ = finger_goal_ = half;
  }
  mj_forward(model_.get(), data_.get());
}

Isometry3d Scene::ToolPose() const {
  return Pose(data_->site_xpos + 3 * tcp_site_, data_->site_xmat + 9 * tcp_site_);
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

void Scene::CloseGripper() { finger_goal_ = gripper_act_ >= 0 ? 255.0 : -kFingerOvershoot; }

double Scene::GripperOpening() const {
  if (gripper_act_ >= 0) {
    // The 2F-85's pads: distance between the two pad bodies along the closing axis.
    const int l = mj_name2id(model_.get(), mjOBJ_BODY, "rq_left_pad");
    const int r = mj_name2id(model_.get(), mjOBJ_BODY, "rq_right_pad");
    if (l < 0 || r < 0) return 0.0;
    const Eigen::Map<const Vector3d> pl(data_->xpos + 3 * l), pr(data_->xpos + 3 * r);
    const Vector3d x_T = ToolPose().linear().col(0);
    return std::abs((pl - pr).dot(x_T));
  }
  return data_->qpos[finger_qpos_[0]] + data_->qpos[finger_qpos_[1]];
}

void Scene::Step(const JointVector& q_des, const JointVector& qd_des) {
  mjModel* m = model_.get();
  mjData* d = data_.get();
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

double Scene::time() const { return data_->time; }

Wrench Scene::PlatformWrench() const {
  Wrench w;
  w.force_N = Eigen::Map<const Vector3d>(data_->sensordata + force_adr_);
  w.torque_Nm = Eigen::Map<const Vector3d>(data_->sensordata + torque_adr_);
  return w;
}

int Scene::WarningCount() const {
  int n = 0;
  for (int i = 0; i < mjNWARNING; ++i) n += data_->warning[i].number;
  return n;
}

void Scene::Forward() { mj_forward(model_.get(), data_.get()); }

}  // namespace graspkit::sim
