#pragma once
// Internal to graspkit::sim: shared by the primitive and the high-fidelity scene writers.

#include <Eigen/Geometry>
#include <functional>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "graspkit/sim/scene.h"

struct mjModel_;

namespace graspkit::sim::internal {

// How far past "closed" the finger servo's closing target lies, metres, so that the force limit
// (not the stiffness) sets the grip force (written into the MJCF, used by Scene::CloseGripper).
inline constexpr double kFingerOvershoot = 0.03;

// The built-in gripper's finger along the closing axis: the pad, then the finger plate behind it,
// metres (scene_xml.cpp builds them; Scene::finger_thickness_m reports their sum).
inline constexpr double kPadThickness = 0.004;
inline constexpr double kFingerThickness = 0.01;

// Flange → TCP distance of the built-in gripper (middle of the pads), metres.
double TcpOffset(const GripperParams& g);

// R_BC of the overhead camera: straight down, turned by SceneParams::camera_rpy_rad.
Eigen::Matrix3d CameraRotation(const SceneParams& p);

// Pieces of the MJCF shared by the primitive and the high-fidelity scenes.
void WriteHeader(std::ostringstream& os, const SceneParams& p);     // <mujoco>, compiler .. statistic
void WriteCellAssets(std::ostringstream& os, const SceneParams& p);  // floor and platform materials
void WriteCellWorld(std::ostringstream& os, const SceneParams& p);  // floor, light, camera, pedestal
using ObjectWriter =
    std::function<void(std::ostringstream& os, const ObjectPlacement& o, const std::string& indent)>;
void WritePrimitiveObject(std::ostringstream& os, const ObjectPlacement& o, const std::string& indent);
// The platform with its sensor site and fixed objects, then the free objects; `z_offsets`
// raises an object's frame (meshes whose origin is not at their lowest point).
void WritePlatformAndObjects(std::ostringstream& os, const SceneParams& p, const ObjectWriter& write_object,
                             const std::map<std::string, double>& z_offsets);
void WriteSensors(std::ostringstream& os);
// The held chessboard's geoms in the flange body, and its materials (calibration_board.cpp).
void WriteHeldBoard(std::ostringstream& os, const HeldChessboard& board, const std::string& indent);
void WriteBoardMaterials(std::ostringstream& os);

// Makes MuJoCo report instead of exiting: from then on mju_error throws DataError ("MuJoCo
// error: ...") and warnings are only counted (mjData::warning), never printed. Installs both
// handlers process-wide, once; thread-safe. Every entry point of graspkit::sim that calls MuJoCo
// calls this first.
void InstallMujocoHandlers();

// Parses and compiles MJCF text (files it names are read from disk); the caller owns the model.
// Throws DataError with MuJoCo's message.
mjModel_* CompileXml(const std::string& xml);

// The high-fidelity scene (UR5e + 2F-85 + YCB objects from params.asset_dir) as MJCF text.
// Throws DataError naming a missing asset file or folder.
// `z_offsets`: as WritePlatformAndObjects.
std::string BuildHighFidelityXml(const SceneParams& params, const std::map<std::string, double>& z_offsets);

// Whether the high-fidelity scene has a YCB model for a built-in object.
bool HasHighFidelityModel(const std::string& object);
// Whether the high-fidelity scene builds the object from a model file (its own or a YCB twin).
bool HasModelFile(const ObjectModel& model);

// An object with a model file alone, on a free joint (object_set.cpp measures it).
// Throws DataError naming a missing file.
std::string BuildObjectOnlyXml(const ObjectModel& model);

// The vertices of body `body`'s collision meshes in the body's frame, p_OV, from the compiled
// model (each mesh geom's geom_pos and geom_quat). A mesh collides unless its contype and
// conaffinity are both 0 (MuJoCo pairs contype with the other geom's conaffinity). One rule for
// what an object stands on: LoadObjectSet measures the stand-in box from these vertices and the
// high-fidelity Scene rests the same lowest vertex on the platform.
std::vector<Eigen::Vector3d> CollisionMeshVertices(const mjModel_* m, int body);

// Joint, actuator and site names of the two arms.
inline constexpr const char* kPrimitiveJoints[6] = {"joint1", "joint2", "joint3",
                                                    "joint4", "joint5", "joint6"};
inline constexpr const char* kPrimitiveServos[6] = {"servo1", "servo2", "servo3",
                                                    "servo4", "servo5", "servo6"};
inline constexpr const char* kUr5eJoints[6] = {"shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint",
                                               "wrist_1_joint",      "wrist_2_joint",       "wrist_3_joint"};
inline constexpr const char* kUr5eServos[6] = {"shoulder_pan", "shoulder_lift", "elbow",
                                               "wrist_1",      "wrist_2",       "wrist_3"};

}  // namespace graspkit::sim::internal
