#pragma once
/// @file
/// A folder of object folders as the objects of the high-fidelity cell (issue 28 item 1): each
/// folder holds one MJCF model of one object, either `model.xml` (the Google Scanned Objects
/// layout of shared/assets/mujoco/gso: a body of one visual mesh and convex collision meshes) or
/// the YCB layout of shared/assets/mujoco/ycb (`NAME.xml` beside an `assets/` folder, the geoms
/// straight in the worldbody). The files are read where they lie, never copied.
///
/// Each loadable object becomes an ObjectModel whose `mjcf` is its file and whose primitives are
/// one stand-in box: its collision meshes' least rectangle seen from above (FootprintOf), their
/// height and their mass. Placement, pile drops and reports use the stand-in; the cell renders
/// and simulates the meshes.

#include <filesystem>
#include <string>
#include <vector>

#include "graspkit/sim/objects.h"

namespace graspkit::sim {

/// Scanned packaging is hollow, so its convex hull at MuJoCo's 1000 kg/m³ is several times too
/// heavy (a cereal box of 2.5 L would weigh 2.5 kg). 400 kg/m³ puts the median GSO object at
/// about 0.12 kg (README: 0.3 kg at 1000) — a boxed game or a supplement bottle of 100-150 g.
inline constexpr double kDefaultObjectDensity = 400.0;

/// How an object set is read.
struct ObjectSetParams {
  std::filesystem::path dir;  ///< The folder of object folders. @pre exists.
  /// Folder names, one a line (blank lines and `#` comments skipped), to take instead of every
  /// folder; empty: every folder, in name order.
  std::filesystem::path list_file;
  /// Density of the collision geoms that give no mass of their own, kg/m³. @pre in [10, 5000].
  double density_kg_m3 = kDefaultObjectDensity;
  /// The gripper's opening: an object whose narrowest side seen from above is wider than this
  /// less `opening_margin_m` is left out. The Robotiq 2F-85 opens 85 mm. @pre in (0.01, 0.3].
  double max_opening_m = 0.085;
  double opening_margin_m = 0.005;  ///< @pre in [0, 0.05].

  /// @throws std::invalid_argument naming the first bad field.
  void Validate() const;
};

/// An object folder the set left out, and why ("no model.xml or NAME.xml", MuJoCo's message,
/// "92 mm across at its narrowest: wider than the gripper's 85 mm less 5 mm", "not in the set").
struct SkippedObject {
  std::string folder;
  std::string reason;
};

/// The objects of a set, and what was left out.
struct ObjectSet {
  std::filesystem::path dir;          ///< Where it was read from; empty: no set.
  std::vector<ObjectModel> objects;   ///< Name order of their folders; names are unique.
  std::vector<SkippedObject> skipped;

  bool empty() const { return objects.empty(); }
  std::vector<std::string> names() const;
  /// The object called `name` (its ObjectModel::name or its folder's), or nullptr.
  const ObjectModel* Find(const std::string& name) const;
};

/// The object name a folder gets: lower case, every character outside [a-z0-9_] an underscore
/// ("3D_Dollhouse_Sink" → "3d_dollhouse_sink").
std::string ObjectNameOfFolder(const std::string& folder);

/// Reads every object folder of `params.dir` (or those `list_file` names): finds its model file,
/// compiles the object alone in MuJoCo and measures its collision meshes. A folder that has no
/// model, fails to compile, has no collision mesh, is too wide for the gripper, or is named twice
/// is put in `skipped` with its reason; the rest go on.
/// @throws std::invalid_argument as ObjectSetParams::Validate.
/// @throws DataError when `dir` is not a folder or the list file cannot be read (naming it), or
///   when no object of the set loads (naming the first reason).
ObjectSet LoadObjectSet(const ObjectSetParams& params);

}  // namespace graspkit::sim
