#pragma once
/// @file
/// The objects of the simulated experiments, built from MuJoCo primitives by the project
/// (SPEC §7: screwdriver, banana, hammer, wrench; SPEC §8, Table 2: pliers, shampoo bottle,
/// mouse, glasses case, glue stick, screwdriver).
///
/// Frame O of an object: x along its long axis, z up, the lowest point at z = 0 (the object
/// lies on the platform in this pose), origin near the middle of its footprint.

#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <string>
#include <vector>

namespace graspkit::sim {

/// A MuJoCo primitive shape.
enum class PrimitiveType { kBox, kCapsule, kSphere, kCylinder, kEllipsoid };

/// One collision-and-visual primitive of an object, in the object frame O.
struct PrimitiveGeom {
  PrimitiveType type = PrimitiveType::kBox;
  /// Box / ellipsoid: half sizes (x, y, z). Sphere: (radius, -, -). Capsule / cylinder given by
  /// `from_O`/`to_O`: (radius, -, -). Metres. @pre > 0 where used.
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_O = Eigen::Vector3d::Zero();     ///< Centre (box, sphere, ellipsoid), metres.
  double yaw = 0.0;                                  ///< Rotation about z_O of a box or ellipsoid, radians.
  Eigen::Vector3d from_O = Eigen::Vector3d::Zero();  ///< Capsule / cylinder axis start, metres.
  Eigen::Vector3d to_O = Eigen::Vector3d::Zero();    ///< Capsule / cylinder axis end, metres.
  double mass_kg = 0.0;                              ///< @pre > 0.
  std::array<double, 4> rgba{0.6, 0.6, 0.6, 1.0};
};

/// An object made of primitives.
struct ObjectModel {
  std::string name;                  ///< MJCF body name. @pre [a-z0-9_]+, not empty.
  std::vector<PrimitiveGeom> geoms;  ///< @pre not empty.
  double friction = 0.6;             ///< Sliding friction coefficient of its surfaces. @pre > 0.
  /// A model file (MJCF) that is this object in the high-fidelity cell (object_set.h); `geoms`
  /// then hold its stand-in: one box, the meshes' footprint (FootprintOf), height and mass.
  /// Empty: the primitives are the object.
  std::filesystem::path mjcf;
  /// With `mjcf`: density of its collision geoms that give no mass, kg/m³; 0: MuJoCo's 1000. @pre ≥ 0.
  double density_kg_m3 = 0.0;
  std::string folder;  ///< With `mjcf`: the object folder's name, as the user wrote it.

  /// @throws std::invalid_argument naming the object and the first bad field.
  void Validate() const;

  /// Total mass, kg.
  double mass_kg() const;
};

/// The names of the built-in objects, in a fixed order: the paper's four simulated objects
/// (screwdriver, banana, hammer, wrench), then the rest of Table 2 (pliers, shampoo, mouse,
/// glasses_case, glue_stick).
const std::vector<std::string>& BuiltinObjectNames();

/// The paper's four simulated objects (§3.3, Fig 14).
const std::vector<std::string>& PaperObjectNames();

/// The six objects of the real-robot experiment (Table 2): pliers, shampoo, mouse, glasses_case,
/// glue_stick, screwdriver.
const std::vector<std::string>& Table2ObjectNames();

/// An object list as a user writes it: "all", "table2", "paper" or "NAME,NAME,...".
/// @throws std::invalid_argument for an empty list or an unknown name (naming it and the choices).
std::vector<std::string> ObjectNamesFromSpec(const std::string& spec);

/// A built-in object by name.
/// @throws std::invalid_argument "unknown object 'x' (expected one of ...)".
ObjectModel BuiltinObject(const std::string& name);

/// A solid box of half sizes `half_m` resting on z = 0 (the symmetric test object).
/// @throws std::invalid_argument when a half size or the mass is not positive.
ObjectModel BoxObject(const std::string& name, const Eigen::Vector3d& half_m, double mass_kg);

/// "box", "capsule", ... for MJCF.
const char* MjcfTypeName(PrimitiveType type);

}  // namespace graspkit::sim
