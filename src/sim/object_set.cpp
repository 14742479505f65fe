// A folder of object folders as the high-fidelity cell's objects (object_set.h): each model is
// compiled alone once, and its collision meshes give the stand-in box placement works with.
#include "graspkit/sim/object_set.h"

#include <mujoco/mujoco.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <memory>

#include "graspkit/core/error.h"
#include "graspkit/core/text.h"
#include "graspkit/sim/layout.h"
#include "scene_internal.h"

namespace graspkit::sim {
namespace {

namespace fs = std::filesystem;
using Eigen::Vector2d;
using Eigen::Vector3d;

// The folder's model: model.xml (GSO), else its one other .xml (YCB: NAME.xml); empty if neither.
fs::path ModelFileOf(const fs::path& folder) {
  std::error_code ec;
  if (fs::is_regular_file(folder / "model.xml", ec)) return folder / "model.xml";
  std::vector<fs::path> xmls;
  for (const auto& e : fs::directory_iterator(folder, ec)) {
    if (e.is_regular_file(ec) && e.path().extension() == ".xml") xmls.push_back(e.path());
  }
  return xmls.size() == 1 ? xmls[0] : fs::path();
}

double Cross(const Vector2d& o, const Vector2d& a, const Vector2d& b) {
  return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
}

// Andrew's monotone chain: the convex hull, counter-clockwise.
std::vector<Vector2d> ConvexHull(std::vector<Vector2d> p) {
  std::sort(p.begin(), p.end(), [](const Vector2d& a, const Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  if (p.size() < 3) return p;
  std::vector<Vector2d> h(2 * p.size());
  size_t k = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && Cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && Cross(h[k - 2], h[k - 1], p[i - 1]) <= 0) --k;
    h[k++] = p[i - 1];
  }
  h.resize(k - 1);
  return h;
}

// The least-area rectangle around the points: one of its sides lies along a hull edge.
Footprint LeastRectangle(const std::vector<Vector2d>& points) {
  const std::vector<Vector2d> hull = ConvexHull(points);
  Footprint best;
  double best_area = 1e300;
  for (size_t i = 0; i < hull.size(); ++i) {
    const Vector2d e = hull[(i + 1) % hull.size()] - hull[i];
    if (e.norm() < 1e-12) continue;
    const double yaw = std::atan2(e.y(), e.x());
    const Vector2d u(std::cos(yaw), std::sin(yaw)), v(-u.y(), u.x());
    Vector2d lo = Vector2d::Constant(1e300), hi = Vector2d::Constant(-1e300);
    for (const Vector2d& q : hull) {
      const Vector2d c(u.dot(q), v.dot(q));
      lo = lo.cwiseMin(c);
      hi = hi.cwiseMax(c);
    }
    const Vector2d size = hi - lo;
    if (size.prod() >= best_area) continue;
    best_area = size.prod();
    const Vector2d mid = (lo + hi) / 2;
    best.centre_O = mid.x() * u + mid.y() * v;
    best.half_m = size / 2;
    best.yaw_O = yaw;
  }
  return best;
}

struct MeasuredObject {
  Footprint footprint;
  double z_min = 0, z_max = 0, mass_kg = 0;
};

// Compiles the object alone and measures its collision meshes in its frame O.
MeasuredObject Measure(const ObjectModel& model) {
  internal::InstallMujocoHandlers();
  std::unique_ptr<mjModel, void (*)(mjModel*)> m(internal::CompileXml(internal::BuildObjectOnlyXml(model)),
                                                  mj_deleteModel);
  const int body = mj_name2id(m.get(), mjOBJ_BODY, model.name.c_str());
  std::vector<Vector2d> xy;
  MeasuredObject out;
  out.z_min = 1e300;
  out.z_max = -1e300;
  for (const Vector3d& p_O : internal::CollisionMeshVertices(m.get(), body)) {
    xy.push_back(p_O.head<2>());
    out.z_min = std::min(out.z_min, p_O.z());
    out.z_max = std::max(out.z_max, p_O.z());
  }
  GRASPKIT_CHECK_DATA(xy.size() >= 3, "no collision mesh");
  out.footprint = LeastRectangle(xy);
  out.mass_kg = m->body_mass[body];
  GRASPKIT_CHECK_DATA(std::isfinite(out.mass_kg) && out.mass_kg > 0, "its collision meshes weigh nothing");
  return out;
}

std::vector<std::string> ReadList(const fs::path& file) {
  std::ifstream in(file);
  GRASPKIT_CHECK_DATA(in.good(), "cannot read the object list ", file.string());
  std::vector<std::string> names;
  for (std::string line; std::getline(in, line);) {
    if (const size_t hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    const size_t a = line.find_first_not_of(" \t\r"), b = line.find_last_not_of(" \t\r");
    if (a != std::string::npos) names.push_back(line.substr(a, b - a + 1));
  }
  GRASPKIT_CHECK_DATA(!names.empty(), "the object list ", file.string(), " names no folder");
  return names;
}

}  // namespace

void ObjectSetParams::Validate() const {
  GRASPKIT_CHECK_ARG(!dir.empty(), "the object set needs a folder");
  GRASPKIT_CHECK_ARG(std::isfinite(density_kg_m3) && density_kg_m3 >= 10 && density_kg_m3 <= 5000,
                     "object density must be in [10, 5000] kg/m3, got ", density_kg_m3);
  GRASPKIT_CHECK_ARG(std::isfinite(max_opening_m) && max_opening_m > 0.01 && max_opening_m <= 0.3,
                     "gripper opening must be in (0.01, 0.3] m, got ", max_opening_m);
  GRASPKIT_CHECK_ARG(std::isfinite(opening_margin_m) && opening_margin_m >= 0 && opening_margin_m <= 0.05,
                     "opening margin must be in [0, 0.05] m, got ", opening_margin_m);
}

std::vector<std::string> ObjectSet::names() const {
  std::vector<std::string> out;
  for (const ObjectModel& m : objects) out.push_back(m.name);
  return out;
}

const ObjectModel* ObjectSet::Find(const std::string& name) const {
  for (const ObjectModel& m : objects)
    if (m.name == name || m.folder == name) return &m;
  return nullptr;
}

std::string ObjectNameOfFolder(const std::string& folder) {
  std::string s = folder;
  for (char& c : s) {
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_')) c = '_';
  }
  return s;
}

ObjectSet LoadObjectSet(const ObjectSetParams& params) {
  params.Validate();
  std::error_code ec;
  GRASPKIT_CHECK_DATA(fs::is_directory(params.dir, ec), "no such object set folder: ", params.dir.string());
  std::vector<std::string> folders;
  if (!params.list_file.empty()) {
    folders = ReadList(params.list_file);
  } else {
    for (const auto& e : fs::directory_iterator(params.dir, ec))
      if (e.is_directory(ec)) folders.push_back(e.path().filename().string());
    std::sort(folders.begin(), folders.end());
  }
  ObjectSet set;
  set.dir = params.dir;
  std::map<std::string, std::string> folder_of_name;
  for (const std::string& folder : folders) {
    const auto skip = [&](const std::string& why) { set.skipped.push_back({folder, why}); };
    const fs::path dir = params.dir / folder;
    if (!fs::is_directory(dir, ec)) {
      skip("not in the set");
      continue;
    }
    ObjectModel model;
    model.name = ObjectNameOfFolder(folder);
    model.folder = folder;
    model.mjcf = ModelFileOf(dir);
    model.density_kg_m3 = params.density_kg_m3;
    if (model.mjcf.empty()) {
      skip("no model.xml (nor one NAME.xml)");
      continue;
    }
    if (const auto it = folder_of_name.find(model.name); it != folder_of_name.end()) {
      skip("its object name " + model.name + " is " + it->second + "'s too (listed twice?)");
      continue;
    }
    MeasuredObject measured;
    try {
      measured = Measure(model);
    } catch (const std::exception& e) {
      skip(e.what());
      continue;
    }
    const double narrow = 2 * measured.footprint.half_m.minCoeff();
    if (narrow > params.max_opening_m - params.opening_margin_m) {
      std::string why;
      Appendf(&why, "%.0f mm across at its narrowest: wider than the gripper's %.0f mm less %.0f mm", 1000 * narrow,
              1000 * params.max_opening_m, 1000 * params.opening_margin_m);
      skip(why);
      continue;
    }
    // The stand-in: the footprint's box from the lowest to the highest point (the scene raises
    // the mesh so that its lowest point rests on the platform, so the box starts at z = 0).
    PrimitiveGeom box;
    box.type = PrimitiveType::kBox;
    const double height = measured.z_max - measured.z_min;
    box.size = Vector3d(measured.footprint.half_m.x(), measured.footprint.half_m.y(), std::max(height / 2, 0.001));
    box.p_O = Vector3d(measured.footprint.centre_O.x(), measured.footprint.centre_O.y(), box.size.z());
    box.yaw = measured.footprint.yaw_O;
    box.mass_kg = measured.mass_kg;
    model.geoms = {box};
    folder_of_name.emplace(model.name, folder);
    set.objects.push_back(std::move(model));
  }
  GRASPKIT_CHECK_DATA(!set.objects.empty(), "no object of the set ", params.dir.string(), " loaded (",
                      set.skipped.size(), " skipped; ", set.skipped.empty() ? std::string("the folder is empty")
                                                                             : set.skipped[0].folder + ": " +
                                                                                   set.skipped[0].reason,
                      ")");
  return set;
}

}  // namespace graspkit::sim
