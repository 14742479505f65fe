#pragma once
/// @file
/// The simulated work cell of SPEC §7 in MuJoCo 2.2.2: a UR arm built from the kinematics'
/// DH table, a parallel-jaw gripper, a platform on a six-axis force/torque sensor, a fixed
/// overhead RGB-D camera and the objects. The scene writes its own MJCF (`BuildSceneXml`) and
/// owns the compiled mjModel / mjData (`Scene`).
///
/// Frames: B the robot base = MuJoCo's world frame (z up); i = 1..6 the DH frames, each the
/// frame of MuJoCo body `link<i>` (so MuJoCo's joint angles are the kinematics' joint angles);
/// F = frame 6, the flange; T the tool centre point (between the pads, at their middle);
/// P the platform top centre (axes parallel to B); S the force/torque sensor site under the
/// platform (axes parallel to B); C the camera (x right, y down, z along the optical axis);
/// O an object's frame (objects.h).

#include <Eigen/Geometry>
#include <array>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "graspkit/core/camera.h"
#include "graspkit/core/kinematics/robot_model.h"
#include "graspkit/sim/object_set.h"
#include "graspkit/sim/objects.h"

struct mjModel_;
struct mjData_;

namespace graspkit::sim {

/// The platform on the force/torque sensor.
struct PlatformParams {
  Eigen::Vector3d p_BP{0.45, 0.0, 0.10};    ///< Top centre in the base frame, metres. @pre finite.
  Eigen::Vector2d half_size_m{0.25, 0.20};  ///< Half extents along x_B, y_B. @pre > 0.
  double thickness_m = 0.02;                ///< @pre > 0.
  double friction = 0.5;                    ///< @pre > 0.
  /// Colour of its top, RGBA. @pre each in [0, 1].
  std::array<double, 4> rgba{0.8, 0.8, 0.78, 1.0};
};

/// The lights of the rendered images: one directional light above the platform, aimed at its
/// centre, and MuJoCo's headlight (a light at the camera). Grey intensities in [0, 1].
struct LightingParams {
  /// The top light's position in the platform frame P, metres. @pre finite, z > 0.1.
  Eigen::Vector3d p_PL{0.0, 0.0, 1.5};
  double diffuse = 0.35;           ///< Top light. @pre in [0, 1].
  double headlight_ambient = 0.3;  ///< @pre in [0, 1].
  double headlight_diffuse = 0.3;  ///< @pre in [0, 1].
};

/// The built-in parallel-jaw gripper: two fingers on prismatic joints, each driven by its own
/// force-limited position servo, with friction pads.
struct GripperParams {
  double max_opening_m = 0.10;     ///< Pad-to-pad distance fully open. @pre in (0.02, 0.2].
  double grip_force_n = 30.0;      ///< Force limit of each finger servo. @pre > 0.
  double pad_friction = 1.2;       ///< @pre > 0.
  double jaw_m = 0.022;            ///< Pad extent across the closing direction (the grasp's h). @pre > 0.
  double pad_length_m = 0.04;      ///< Pad extent along the approach axis. @pre in (0.005, 0.06].
  double closing_speed_mps = 0.1;  ///< Speed of each finger's servo target when closing. @pre > 0.
};

/// Where an object lies. Position in the platform frame P (on its top surface), yaw about z.
struct ObjectPlacement {
  ObjectModel model;
  double x_m = 0.0;  ///< @pre inside the platform.
  double y_m = 0.0;  ///< @pre inside the platform.
  double yaw_rad = 0.0;
  /// Welded to the platform (the torque experiment) rather than free (grasp-and-lift).
  bool fixed = false;
};

/// A calibration chessboard held by the gripper, for eye-to-hand hand-eye calibration (the
/// paper's set-up: the camera fixed above the table). A white plate with (cols + 1) × (rows + 1)
/// squares, square (a, b) black when a + b is even, its face towards +z_F, `standoff_m` beyond
/// the flange (past the fingertips, on a post between the fingers). Visual only: it collides
/// with nothing.
///
/// Board frame M (graspkit/calibration/board.h): inner corner (i, j) at p_M = (i·s, j·s, 0),
/// the lower-right corner of square (i, j); z_M points into the board, so z_M = −z_F.
struct HeldChessboard {
  int cols = 9;              ///< Inner corners along x_M. @pre in [2, 30].
  int rows = 6;              ///< Inner corners along y_M. @pre in [2, 30].
  double square_m = 0.02;    ///< Square side. @pre in [0.005, 0.1].
  double margin_m = 0.02;    ///< White border around the squares. @pre in [0.005, 0.1].
  double standoff_m = 0.13;  ///< Face centre beyond the flange along z_F. @pre in [0.12, 0.5].

  /// @throws std::invalid_argument naming the first bad field.
  void Validate() const;
  /// The board frame M in the flange frame F.
  Eigen::Isometry3d X_FM() const;
  /// The centre of the board's face in M.
  Eigen::Vector3d p_MCentre() const;
  /// Half extents of the white plate along x_M, y_M, metres.
  Eigen::Vector2d half_size_m() const;
};

/// Which models make up the scene.
enum class SceneFidelity {
  kPrimitive,     ///< The project's own: DH capsule arm, two-finger gripper, primitive objects.
  kHighFidelity,  ///< Menagerie UR5e + Robotiq 2F-85 + YCB objects from `asset_dir`.
};

/// Everything that defines a scene.
struct SceneParams {
  /// The arm (its DH table shapes the MJCF arm). High fidelity uses RobotModel::Ur5e().
  RobotModel robot = RobotModel::Ur5();
  /// Overhead camera intrinsics. MuJoCo 2.2.2 renders square pixels only. @pre fx == fy.
  CameraIntrinsics camera{615.0, 615.0, 320.0, 240.0, 640, 480, {}};
  double camera_height_m = 0.70;  ///< Optical centre above the platform top. @pre > 0.1.
  /// Camera position offset from the point above the platform centre (x_B, y_B), metres.
  Eigen::Vector2d camera_offset_m{0.0, 0.0};
  /// The camera's turn away from looking straight down, as roll, pitch, yaw of C relative to the
  /// straight-down frame (graspkit/core/rotation.h's fixed-axis convention):
  /// R_BC = diag(1, −1, −1) · RotationFromRpy(roll, pitch, yaw). Radians. @pre finite, each |·| ≤ 0.5.
  Eigen::Vector3d camera_rpy_rad{0.0, 0.0, 0.0};
  LightingParams lighting;
  PlatformParams platform;
  GripperParams gripper;
  std::vector<ObjectPlacement> objects;
  /// A chessboard held by the gripper (`sim calibration-views`). Primitive fidelity only.
  std::optional<HeldChessboard> board;
  double timestep_s = 0.002;  ///< @pre in (0, 0.01].
  SceneFidelity fidelity = SceneFidelity::kPrimitive;
  /// The folder holding `menagerie/` and `ycb/` (shared/assets/mujoco). High fidelity only.
  std::filesystem::path asset_dir;
  /// The objects the experiments draw by name (CellObject), from a folder (LoadObjectSet; high
  /// fidelity), and the folders it left out, which the reports list. Empty: the built-in objects
  /// (their YCB models in the high-fidelity cell).
  ObjectSet object_set;

  /// @throws std::invalid_argument naming the first bad field or placement.
  void Validate() const;
};

/// The platform sensor's reading: the force and torque the sensor exerts on the platform
/// (and everything welded to it), in the sensor frame S (axes parallel to B), torque about S.
struct Wrench {
  Eigen::Vector3d force_N = Eigen::Vector3d::Zero();
  Eigen::Vector3d torque_Nm = Eigen::Vector3d::Zero();
};

/// The MJCF text of the primitive scene (SceneFidelity::kPrimitive).
/// @throws std::invalid_argument as SceneParams::Validate.
std::string BuildSceneXml(const SceneParams& params);

/// The object called `name` of the cell: the object set's when there is one, else the built-in.
/// @throws std::invalid_argument for a name not in the set (naming it and the set), or an unknown
///   built-in (as BuiltinObject).
ObjectModel CellObject(const SceneParams& cell, const std::string& name);

/// The objects a user names: with an object set, "all" (or "fit": the set holds only what the
/// gripper can close on) or NAME,NAME,... of the set; without, ObjectNamesFromSpec.
/// @throws std::invalid_argument naming an unknown object.
std::vector<std::string> CellObjectNames(const SceneParams& cell, const std::string& spec);

/// A cell as a user names it (the sim commands' --robot, --assets, --object-set).
struct CellSpec {
  std::string robot = "ur5";  ///< "ur5" or "ur5e" (RobotModel::FromName).
  /// The folder of the high-fidelity models (SceneParams::asset_dir); empty: the primitive cell.
  std::filesystem::path assets;
  ObjectSetParams object_set;  ///< Read when its `dir` is set (LoadObjectSet); else the built-in objects.
};

/// The SceneParams of `spec`, its object set loaded (the folders the set left out in
/// `object_set.skipped`, for the caller to report).
/// @throws std::invalid_argument for an unknown robot or as ObjectSetParams::Validate; DataError as
///   LoadObjectSet.
SceneParams CellSceneParams(const CellSpec& spec);

/// The looks `synth` varies per scene and `sim clutter --vary-looks` per round, drawn into `cell`:
/// the platform's grey in [0.55, 0.9] with each channel ±0.05 off it, the top light ±0.4 m across
/// and 1 to 2 m above the platform with diffuse 0.2 to 0.5, and the headlight's ambient and
/// diffuse in [0.15, 0.4]. `uniform(lo, hi)` is the caller's seeded draw in [lo, hi), called ten
/// times in a fixed order: the same draws give the same looks.
void DrawCellLooks(SceneParams& cell, const std::function<double(double lo, double hi)>& uniform);

/// Whether the high-fidelity scene has a YCB model of built-in object `name` (banana, wrench,
/// screwdriver, hammer: the paper's four); it builds any other from its primitives.
bool HasHighFidelityModel(const std::string& name);

/// One line naming the cell: "UR5 (DH capsules) + two-finger gripper", or the high-fidelity
/// models' names.
std::string DescribeCell(const SceneParams& params);

/// A compiled scene and its simulation state (MuJoCo's model/data split, owned together).
///
/// MuJoCo's errors: its default handler prints and calls exit(). The first Scene installs, once
/// and for the whole process, an `mju_user_error` handler that throws DataError("MuJoCo error:
/// ...") instead, and an `mju_user_warning` handler that keeps warnings silent (they are still
/// counted, WarningCount()). So every member that steps or recomputes the simulation (Step,
/// Settle, Forward, ResetArm) may throw DataError, say on a MuJoCo stack overflow; the scene's
/// state is unspecified afterwards and the scene should be discarded (destroying it is safe).
class Scene {
 public:
  /// Writes the MJCF, compiles it and places the arm at start_configuration().
  /// @throws std::invalid_argument as SceneParams::Validate.
  /// @throws DataError when an asset is missing (high fidelity: names the path), MuJoCo
  ///   rejects the model or fails to allocate its data (with MuJoCo's message), or the start
  ///   pose (0.3 m above and beside the platform) is out of the arm's reach (names the pose).
  explicit Scene(const SceneParams& params);
  ~Scene();
  Scene(Scene&&) noexcept;
  Scene& operator=(Scene&&) noexcept;
  Scene& operator=(const Scene&) = delete;  // a copy is made by Clone only

  /// An exact copy of the scene as it is now: the compiled model (mj_copyModel) and the whole
  /// simulation state (mj_copyData), so stepping the copy gives bit for bit what stepping this
  /// scene would. Much cheaper than compiling the MJCF again (synth runs every grasp candidate in
  /// a copy of the settled scene).
  /// @throws DataError when MuJoCo cannot allocate the copy.
  std::unique_ptr<Scene> Clone() const;

  const mjModel_* model() const { return mj_.model.get(); }
  mjData_* data() { return mj_.data.get(); }
  const mjData_* data() const { return mj_.data.get(); }
  const SceneParams& params() const { return params_; }
  const std::string& xml() const { return xml_; }

  /// The arm's kinematics with the gripper's flange → TCP offset X_FT; IK with it reaches T.
  const RobotModel& robot() const { return robot_; }
  /// The overhead camera in the base frame.
  const Eigen::Isometry3d& X_BC() const { return X_BC_; }
  const CameraIntrinsics& camera() const { return params_.camera; }
  /// Height of the platform top in B, metres.
  double platform_top_z() const { return params_.platform.p_BP.z(); }
  /// The arm's configuration at construction: the tool above and beside the platform, out of
  /// the camera's view, pointing down.
  const JointVector& start_configuration() const { return q_start_; }

  int num_objects() const { return static_cast<int>(objects_.size()); }
  /// @throws std::invalid_argument naming the object and the ones present.
  int FindObject(const std::string& name) const;
  const std::string& object_name(int i) const;
  bool object_fixed(int i) const;
  /// MuJoCo body id of object i.
  int object_body(int i) const;
  /// X_BO of object i now.
  Eigen::Isometry3d ObjectPose(int i) const;
  /// Centre of mass of object i in B now.
  Eigen::Vector3d ObjectCom(int i) const;
  /// The object's principal axis of least inertia (its long axis) projected on the horizontal
  /// plane, unit, in B.
  Eigen::Vector3d ObjectLongAxis(int i) const;
  /// The object a MuJoCo geom belongs to, or −1.
  int ObjectOfGeom(int geom_id) const;
  /// Puts free object i at X_BO (O in B, metres) at rest: writes its free joint's position and
  /// orientation and zeroes its velocity. Nothing else is recomputed: call Forward() (or Step)
  /// before reading poses, contacts or sensors. @pre X_BO's rotation is orthonormal (its
  /// quaternion is written as it comes, not renormalised).
  /// @throws std::invalid_argument when i is out of range ("object index I out of range (the
  ///   scene has N objects)"), X_BO is not finite, or object i is fixed ("object 'NAME' is
  ///   fixed to the platform; only a free object can be moved").
  void SetObjectPose(int i, const Eigen::Isometry3d& X_BO);
  /// The vertices of object i's mesh geoms (the YCB scans of the high-fidelity cell) in its
  /// frame O, metres: p_OV for every vertex V of every mesh geom of the object, geom by geom in
  /// MuJoCo's order. Empty when the object has no mesh (every primitive object). From the state
  /// after the last step or Forward(), as ObjectPose.
  /// @throws std::invalid_argument when i is out of range (as SetObjectPose).
  std::vector<Eigen::Vector3d> ObjectMeshVertices(int i) const;

  /// Arm joint angles now.
  JointVector ArmPositions() const;
  /// Puts the arm at q at rest (servo targets = q) and the gripper open; recomputes the state.
  void ResetArm(const JointVector& q);
  /// The tool frame T in B from the simulation (MuJoCo site `tcp`).
  Eigen::Isometry3d ToolPose() const;

  /// Commands the gripper to open to a pad-to-pad distance (clamped to what it can do).
  void OpenGripper(double opening_m);
  /// Commands the gripper to close with its force-limited servos.
  void CloseGripper();
  /// Pad-to-pad distance now, metres.
  double GripperOpening() const;
  /// Pad-to-pad distance fully open, metres.
  double max_opening_m() const { return max_opening_m_; }
  /// How far the fingertips reach beyond the TCP along the approach axis, metres.
  double tcp_to_fingertip_m() const { return tcp_to_fingertip_m_; }
  /// A finger's extent across the closing direction (the pad's width along the jaw), metres:
  /// GripperParams::jaw_m, or the 2F-85's pad box as compiled.
  double jaw_width_m() const { return jaw_width_m_; }
  /// A finger's extent along the closing axis, outward from the pad face, metres: the built-in
  /// gripper's pad and finger plate, or the 2F-85's pad box as compiled (the follower link
  /// behind it left out).
  double finger_thickness_m() const { return finger_thickness_m_; }
  /// Sum of MuJoCo's warning counters (instability, buffer overflows) since construction.
  int WarningCount() const;

  /// One control period: arm servo targets q_des with velocity and gravity feed-forward
  /// (what a UR controller adds to its position loop), then one physics step.
  void Step(const JointVector& q_des, const JointVector& qd_des);
  /// Physics steps with the arm holding its servo targets.
  void Settle(double duration_s);
  double time() const;
  double timestep() const { return params_.timestep_s; }

  /// The platform's six-axis sensor now (valid after a step or Forward()).
  Wrench PlatformWrench() const;

  /// Recomputes positions, velocities and sensors for the current state without stepping.
  void Forward();

 private:
  struct ModelDeleter {
    void operator()(mjModel_* m) const;
  };
  struct DataDeleter {
    void operator()(mjData_* d) const;
  };
  // The compiled model and its simulation state, owned together. Copying copies both
  // (mj_copyModel, mj_copyData), so Scene's own copy, which Clone uses, is the defaulted one:
  // every other member is plain data and is copied as it is.
  struct Mujoco {
    std::unique_ptr<mjModel_, ModelDeleter> model;
    std::unique_ptr<mjData_, DataDeleter> data;
    Mujoco() = default;
    Mujoco(const Mujoco& other);
    Mujoco(Mujoco&&) noexcept = default;
    Mujoco& operator=(Mujoco&&) noexcept = default;
    Mujoco& operator=(const Mujoco&) = delete;
  };
  struct ObjectInfo {
    std::string name;
    int body = -1;
    bool fixed = false;
  };
  Scene(const Scene& other);  // Clone's
  void Bind();

  SceneParams params_;
  std::string xml_;
  Mujoco mj_;
  RobotModel robot_;
  Eigen::Isometry3d X_BC_ = Eigen::Isometry3d::Identity();
  JointVector q_start_ = JointVector::Zero();
  std::vector<ObjectInfo> objects_;
  std::vector<int> object_of_body_;
  int arm_qpos_[6]{}, arm_dof_[6]{}, arm_act_[6]{};
  JointVector arm_damping_ = JointVector::Zero();
  int finger_act_[2]{-1, -1}, finger_qpos_[2]{-1, -1};
  int gripper_act_ = -1;                            // high fidelity: the 2F-85's single actuator
  double finger_target_ = 0.0, finger_goal_ = 0.0;  // servo target (ramped) and where it goes
  JointVector q_hold_ = JointVector::Zero();
  int tcp_site_ = -1, flange_site_ = -1;
  int force_adr_ = -1, torque_adr_ = -1;
  double max_opening_m_ = 0.0, tcp_to_fingertip_m_ = 0.0;
  double jaw_width_m_ = 0.0, finger_thickness_m_ = 0.0;
};

}  // namespace graspkit::sim
