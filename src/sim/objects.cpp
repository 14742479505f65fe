#include "graspkit/sim/objects.h"

#include <cmath>
#include <sstream>

#include "graspkit/core/angles.h"
#include "graspkit/core/error.h"

namespace graspkit::sim {
namespace {

using Eigen::Vector3d;
using Rgba = std::array<double, 4>;

PrimitiveGeom Box(const Vector3d& half, const Vector3d& p, double mass, const Rgba& rgba, double yaw = 0) {
  PrimitiveGeom g;
  g.type = PrimitiveType::kBox;
  g.size = half;
  g.p_O = p;
  g.yaw = yaw;
  g.mass_kg = mass;
  g.rgba = rgba;
  return g;
}

PrimitiveGeom Capsule(double r, const Vector3d& from, const Vector3d& to, double mass, const Rgba& rgba) {
  PrimitiveGeom g;
  g.type = PrimitiveType::kCapsule;
  g.size = Vector3d(r, 0, 0);
  g.from_O = from;
  g.to_O = to;
  g.mass_kg = mass;
  g.rgba = rgba;
  return g;
}

// Dimensions are those of common household items; masses of the real materials, rounded.
ObjectModel Screwdriver() {
  ObjectModel o{"screwdriver", {}, 0.7};
  const double r = 0.016;
  o.geoms.push_back(Capsule(r, {-0.075, 0, r}, {0.0, 0, r}, 0.08, {0.85, 0.15, 0.1, 1}));        // handle
  o.geoms.push_back(Capsule(0.0035, {0.012, 0, r}, {0.11, 0, r}, 0.03, {0.75, 0.75, 0.78, 1}));  // shaft
  return o;
}

ObjectModel Banana() {
  ObjectModel o{"banana", {}, 0.6};
  // Seven capsules along a 90° arc of radius 0.13 m; the chord lies along x, the banana bends
  // towards −y.
  const double R = 0.13, r = 0.018;
  const int n = 7;
  const double half_arc = DegToRad(45.0);
  auto point = [&](double phi) { return Vector3d(R * std::sin(phi), R * std::cos(phi) - R, r); };
  for (int i = 0; i < n; ++i) {
    const double a = -half_arc + 2 * half_arc * i / n, b = -half_arc + 2 * half_arc * (i + 1) / n;
    const double taper = (i == 0 || i == n - 1) ? 0.8 : 1.0;
    PrimitiveGeom g = Capsule(r * taper, point(a), point(b), 0.15 / n, {0.95, 0.85, 0.2, 1});
    // Keep the tapered ends resting on the platform.
    g.from_O.z() = g.to_O.z() = r * taper;
    o.geoms.push_back(g);
  }
  return o;
}

ObjectModel Hammer() {
  ObjectModel o{"hammer", {}, 0.6};
  o.geoms.push_back(Capsule(0.014, {-0.14, 0, 0.014}, {0.1, 0, 0.014}, 0.15, {0.65, 0.45, 0.25, 1}));
  o.geoms.push_back(Box({0.016, 0.055, 0.016}, {0.115, 0, 0.016}, 0.35, {0.3, 0.3, 0.33, 1}));
  return o;
}

ObjectModel Wrench() {
  ObjectModel o{"wrench", {}, 0.5};
  const Rgba steel{0.7, 0.72, 0.75, 1};
  o.geoms.push_back(Box({0.075, 0.009, 0.004}, {0, 0, 0.004}, 0.1, steel));
  // An open-end head at each end: two jaws around a slot.
  for (double sx : {-1.0, 1.0}) {
    o.geoms.push_back(Box({0.01, 0.02, 0.005}, {sx * 0.08, 0, 0.005}, 0.03, steel));
    o.geoms.push_back(Box({0.008, 0.006, 0.005}, {sx * 0.098, 0.014, 0.005}, 0.01, steel));
    o.geoms.push_back(Box({0.008, 0.006, 0.005}, {sx * 0.098, -0.014, 0.005}, 0.01, steel));
  }
  return o;
}

ObjectModel Pliers() {
  ObjectModel o{"pliers", {}, 0.6};
  const Rgba steel{0.6, 0.62, 0.65, 1}, grip{0.15, 0.3, 0.8, 1};
  o.geoms.push_back(Box({0.025, 0.008, 0.006}, {0.065, 0, 0.006}, 0.04, steel));  // jaws
  o.geoms.push_back(Box({0.012, 0.013, 0.007}, {0.03, 0, 0.007}, 0.05, steel));   // pivot
  for (double sy : {-1.0, 1.0}) {
    o.geoms.push_back(Capsule(0.007, {0.02, sy * 0.006, 0.007}, {-0.1, sy * 0.025, 0.007}, 0.055, grip));
  }
  return o;
}

ObjectModel Shampoo() {
  ObjectModel o{"shampoo", {}, 0.5};
  o.geoms.push_back(Box({0.08, 0.032, 0.022}, {0, 0, 0.022}, 0.35, {0.2, 0.6, 0.85, 1}));
  o.geoms.push_back(Capsule(0.012, {0.088, 0, 0.022}, {0.1, 0, 0.022}, 0.02, {0.95, 0.95, 0.95, 1}));
  return o;
}

ObjectModel Mouse() {
  ObjectModel o{"mouse", {}, 0.6};
  o.geoms.push_back(Box({0.05, 0.03, 0.008}, {0, 0, 0.008}, 0.05, {0.15, 0.15, 0.15, 1}));
  o.geoms.push_back(Capsule(0.02, {-0.03, 0, 0.02}, {0.03, 0, 0.02}, 0.04, {0.25, 0.25, 0.28, 1}));
  return o;
}

ObjectModel GlassesCase() {
  ObjectModel o{"glasses_case", {}, 0.6};
  o.geoms.push_back(Box({0.075, 0.03, 0.02}, {0, 0, 0.02}, 0.12, {0.45, 0.1, 0.5, 1}));
  return o;
}

ObjectModel GlueStick() {
  ObjectModel o{"glue_stick", {}, 0.5};
  const double r = 0.012;
  o.geoms.push_back(Capsule(r, {-0.035, 0, r}, {0.015, 0, r}, 0.025, {0.95, 0.9, 0.2, 1}));
  o.geoms.push_back(
      Capsule(r + 0.0005, {0.018, 0, r + 0.0005}, {0.035, 0, r + 0.0005}, 0.008, {0.9, 0.2, 0.2, 1}));  // cap
  return o;
}

std::string JoinNames() {
  std::ostringstream os;
  const auto& names = BuiltinObjectNames();
  for (size_t i = 0; i < names.size(); ++i) os << (i ? ", " : "") << names[i];
  return os.str();
}

bool ValidName(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s) {
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_')) return false;
  }
  return true;
}

}  // namespace

void ObjectModel::Validate() const {
  GRASPKIT_CHECK_ARG(ValidName(name), "object name must be [a-z0-9_]+, got '", name, "'");
  GRASPKIT_CHECK_ARG(!geoms.empty(), "object '", name, "' has no geoms");
  GRASPKIT_CHECK_ARG(std::isfinite(density_kg_m3) && density_kg_m3 >= 0, "object '", name,
                     "' density must be >= 0 kg/m3, got ", density_kg_m3);
  GRASPKIT_CHECK_ARG(std::isfinite(friction) && friction > 0, "object '", name,
                     "' friction must be > 0, got ", friction);
  for (size_t i = 0; i < geoms.size(); ++i) {
    const PrimitiveGeom& g = geoms[i];
    GRASPKIT_CHECK_ARG(std::isfinite(g.mass_kg) && g.mass_kg > 0, "object '", name, "' geom ", i,
                       " mass must be > 0, got ", g.mass_kg);
    const bool axial = g.type == PrimitiveType::kCapsule || g.type == PrimitiveType::kCylinder;
    const int n_size = (g.type == PrimitiveType::kBox || g.type == PrimitiveType::kEllipsoid) ? 3 : 1;
    for (int k = 0; k < n_size; ++k) {
      GRASPKIT_CHECK_ARG(std::isfinite(g.size[k]) && g.size[k] > 0, "object '", name, "' geom ", i, " size[",
                         k, "] must be > 0, got ", g.size[k]);
    }
    if (axial) {
      GRASPKIT_CHECK_ARG(g.from_O.allFinite() && g.to_O.allFinite() && (g.to_O - g.from_O).norm() > 1e-6,
                         "object '", name, "' geom ", i, " needs distinct finite from/to points");
    } else {
      GRASPKIT_CHECK_ARG(g.p_O.allFinite() && std::isfinite(g.yaw), "object '", name, "' geom ", i,
                         " position is not finite");
    }
  }
}

double ObjectModel::mass_kg() const {
  double m = 0;
  for (const PrimitiveGeom& g : geoms) m += g.mass_kg;
  return m;
}

const std::vector<std::string>& BuiltinObjectNames() {
  static const std::vector<std::string> names{"screwdriver", "banana", "hammer",       "wrench",    "pliers",
                                              "shampoo",     "mouse",  "glasses_case", "glue_stick"};
  return names;
}

const std::vector<std::string>& PaperObjectNames() {
  static const std::vector<std::string> names{"screwdriver", "banana", "hammer", "wrench"};
  return names;
}

const std::vector<std::string>& Table2ObjectNames() {
  static const std::vector<std::string> names{"pliers",       "shampoo",    "mouse",
                                              "glasses_case", "glue_stick", "screwdriver"};
  return names;
}

std::vector<std::string> ObjectNamesFromSpec(const std::string& spec) {
  if (spec == "all") return BuiltinObjectNames();
  if (spec == "table2") return Table2ObjectNames();
  if (spec == "paper") return PaperObjectNames();
  std::vector<std::string> names;
  std::stringstream ss(spec);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (!item.empty()) names.push_back(item);
  }
  GRASPKIT_CHECK_ARG(!names.empty(), "object list: expected all, table2, paper or NAME,NAME,..., got \"", spec, "\"");
  for (const std::string& n : names) BuiltinObject(n);  // names an unknown one
  return names;
}

ObjectModel BuiltinObject(const std::string& name) {
  if (name == "screwdriver") return Screwdriver();
  if (name == "banana") return Banana();
  if (name == "hammer") return Hammer();
  if (name == "wrench") return Wrench();
  if (name == "pliers") return Pliers();
  if (name == "shampoo") return Shampoo();
  if (name == "mouse") return Mouse();
  if (name == "glasses_case") return GlassesCase();
  if (name == "glue_stick") return GlueStick();
  throw std::invalid_argument("unknown object '" + name + "' (expected one of " + JoinNames() + ")");
}

ObjectModel BoxObject(const std::string& name, const Eigen::Vector3d& half_m, double mass_kg) {
  GRASPKIT_CHECK_ARG(half_m.allFinite() && half_m.minCoeff() > 0, "box half sizes must be > 0, got (",
                     half_m.x(), ", ", half_m.y(), ", ", half_m.z(), ")");
  GRASPKIT_CHECK_ARG(std::isfinite(mass_kg) && mass_kg > 0, "box mass must be > 0, got ", mass_kg);
  ObjectModel o{name, {}, 0.6};
  o.geoms.push_back(Box(half_m, {0, 0, half_m.z()}, mass_kg, {0.8, 0.5, 0.2, 1}));
  o.Validate();
  return o;
}

const char* MjcfTypeName(PrimitiveType type) {
  switch (type) {
    case PrimitiveType::kBox:
      return "box";
    case PrimitiveType::kCapsule:
      return "capsule";
    case PrimitiveType::kSphere:
      return "sphere";
    case PrimitiveType::kCylinder:
      return "cylinder";
    case PrimitiveType::kEllipsoid:
      return "ellipsoid";
  }
  return "box";
}

}  // namespace graspkit::sim
