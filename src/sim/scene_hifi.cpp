// The high-fidelity scene: MuJoCo Menagerie's UR5e and Robotiq 2F-85 and the YCB objects of
// shared/assets/mujoco, merged into one MJCF (MuJoCo 2.2.2 has no <attach>). The files are read
// from the folder the caller names, never copied.

#include <fstream>
#include <map>
#include <optional>
#include <sstream>

#include "graspkit/core/error.h"
#include "mjcf_writer.h"
#include "scene_internal.h"
#include "xml_lite.h"

namespace graspkit::sim::internal {
namespace {

namespace fs = std::filesystem;

const char* kUr5eFile = "menagerie/universal_robots_ur5e/ur5e.xml";
const char* kGripperFile = "menagerie/robotiq_2f85/2f85.xml";

// The paper's four objects as YCB models.
const std::map<std::string, std::string>& YcbFiles() {
  static const std::map<std::string, std::string> files{
      {"banana", "ycb/MJ011_banana/banana.xml"},
      {"wrench", "ycb/MJ042_adjustable_wrench/adjustable_wrench.xml"},
      {"screwdriver", "ycb/MJ043_phillips_screwdriver/phillips_screwdriver.xml"},
      {"hammer", "ycb/MJ048_hammer/hammer.xml"}};
  return files;
}

// The 2F-85's pinch point in its mounting frame: the middle of the pads at full opening, from
// the pad boxes of 2f85.xml (z = 0.007 + 0.0038 + 0.0609 + 0.0375 + 0.01352 + 0.01875).
constexpr double kGripperTcpZ = 0.14147;

struct Mjcf {
  XmlNode root;
  fs::path dir;
};

Mjcf Load(const fs::path& path) {
  std::error_code ec;
  GRASPKIT_CHECK_DATA(fs::is_regular_file(path, ec), "high-fidelity asset not found: ", path.string(),
                      " (the asset folder should be shared/assets/mujoco)");
  std::ifstream in(path, std::ios::binary);
  GRASPKIT_CHECK_DATA(in.good(), "cannot read ", path.string());
  std::ostringstream ss;
  ss << in.rdbuf();
  Mjcf m{ParseXml(ss.str(), path.string()), path.parent_path()};
  GRASPKIT_CHECK_DATA(m.root.tag == "mujoco", path.string(), ": expected <mujoco>, got <", m.root.tag, ">");
  return m;
}

Mjcf Load(const fs::path& asset_dir, const std::string& relative) { return Load(asset_dir / relative); }

// Makes mesh and texture files absolute (meshdir / texturedir of the file's <compiler>), and
// checks that they exist.
void AbsolutePaths(Mjcf& m) {
  fs::path meshdir = m.dir, texturedir = m.dir;
  if (const XmlNode* c = m.root.Child("compiler")) {
    if (const std::string* d = c->Attr("meshdir")) meshdir = m.dir / *d;
    if (const std::string* d = c->Attr("texturedir")) texturedir = m.dir / *d;
  }
  XmlNode* asset = m.root.Child("asset");
  if (!asset) return;
  for (XmlNode& a : asset->children) {
    const std::string* file = a.Attr("file");
    if (!file || (a.tag != "mesh" && a.tag != "texture")) continue;
    const fs::path full = fs::absolute((a.tag == "mesh" ? meshdir : texturedir) / *file).lexically_normal();
    std::error_code ec;
    GRASPKIT_CHECK_DATA(fs::is_regular_file(full, ec), "high-fidelity asset not found: ", full.string());
    if (a.tag == "mesh" && !a.Attr("name")) a.SetAttr("name", fs::path(*file).stem().string());
    a.SetAttr("file", XmlEscape(full.string()));
  }
}

// Prefixes every name and every reference to one, so that two models can share a file.
void Prefix(XmlNode& n, const std::string& prefix) {
  static const char* kRefs[] = {"name",    "class",  "childclass", "material", "mesh",   "joint",
                                "joint1",  "joint2", "body1",      "body2",    "tendon", "site",
                                "texture", "body",   "target",     "geom1",    "geom2"};
  for (auto& [k, v] : n.attrs) {
    for (const char* r : kRefs) {
      if (k == r) {
        v = prefix + v;
        break;
      }
    }
  }
  for (XmlNode& c : n.children) Prefix(c, prefix);
}

void AppendChildren(XmlNode& to, const XmlNode* from) {
  if (!from) return;
  for (const XmlNode& c : from->children) to.children.push_back(c);
}

std::string Children(const XmlNode* n, int indent) {
  std::string s;
  if (!n) return s;
  for (const XmlNode& c : n->children) s += WriteXml(c, indent);
  return s;
}

// What goes into the object's body: the geoms of the file's one body (the GSO layout), or the
// worldbody's own (the YCB layout).
const XmlNode* ObjectContent(const Mjcf& m, const fs::path& file) {
  const XmlNode* world = m.root.Child("worldbody");
  GRASPKIT_CHECK_DATA(world != nullptr && !world->children.empty(), file.string(), " has no <worldbody> content");
  if (world->children.size() == 1 && world->children[0].tag == "body") return &world->children[0];
  return world;
}

// Collision geoms that give no mass (nor a class that might) weigh `density`.
void SetDensity(XmlNode& n, double density) {
  if (n.tag == "geom" && !n.Attr("mass") && !n.Attr("class") && !(n.Attr("contype") && *n.Attr("contype") == "0")) {
    n.SetAttr("density", Num(density));
  }
  for (XmlNode& c : n.children) SetDensity(c, density);
}

// The model file of a placed object: its own (ObjectModel::mjcf), or the YCB twin of a built-in.
std::optional<Mjcf> ObjectFile(const SceneParams& p, const ObjectModel& model) {
  fs::path file;
  if (!model.mjcf.empty()) {
    file = model.mjcf;
  } else if (const auto it = YcbFiles().find(model.name); it != YcbFiles().end()) {
    file = p.asset_dir / it->second;
  } else {
    return std::nullopt;
  }
  Mjcf m = Load(file);
  AbsolutePaths(m);
  if (XmlNode* world = m.root.Child("worldbody"); world && model.density_kg_m3 > 0) SetDensity(*world, model.density_kg_m3);
  Prefix(m.root, model.name + "_");
  ObjectContent(m, file);  // checks there is one
  return m;
}

}  // namespace

std::string BuildObjectOnlyXml(const ObjectModel& model) {
  SceneParams p;
  const std::optional<Mjcf> m = ObjectFile(p, model);
  GRASPKIT_CHECK_ARG(m.has_value(), "object '", model.name, "' has no model file");
  std::ostringstream os;
  os << "<mujoco model=\"" << model.name << "\">\n  <compiler angle=\"radian\"/>\n  <default>\n"
     << Children(m->root.Child("default"), 4) << "  </default>\n  <asset>\n"
     << Children(m->root.Child("asset"), 4) << "  </asset>\n  <worldbody>\n    <body name=\"" << model.name
     << "\">\n      <freejoint/>\n"
     << Children(ObjectContent(*m, model.mjcf), 6) << "    </body>\n  </worldbody>\n</mujoco>\n";
  return os.str();
}

std::string BuildHighFidelityXml(const SceneParams& p, const std::map<std::string, double>& z_offsets) {
  Mjcf arm = Load(p.asset_dir, kUr5eFile);
  Mjcf hand = Load(p.asset_dir, kGripperFile);
  AbsolutePaths(arm);
  AbsolutePaths(hand);
  Prefix(hand.root, "rq_");
  std::map<std::string, Mjcf> ycb;  // the objects with a model file, by name
  for (const ObjectPlacement& o : p.objects) {
    if (std::optional<Mjcf> m = ObjectFile(p, o.model)) ycb.emplace(o.model.name, std::move(*m));
  }

  // The arm: its base frame is the DH base frame B = world (Menagerie's base body is turned by
  // π about z against UR's DH base), and the gripper hangs from the flange site.
  XmlNode* arm_world = arm.root.Child("worldbody");
  GRASPKIT_CHECK_DATA(arm_world != nullptr, kUr5eFile, " has no <worldbody>");
  XmlNode* base = arm_world->FindNamed("body", "base");
  XmlNode* wrist3 = arm_world->FindNamed("body", "wrist_3_link");
  GRASPKIT_CHECK_DATA(base && wrist3, kUr5eFile, " lacks the bodies base / wrist_3_link");
  base->SetAttr("pos", "0 0 0");
  base->SetAttr("quat", "0 0 0 1");
  const XmlNode* flange = wrist3->FindNamed("site", "attachment_site");
  GRASPKIT_CHECK_DATA(flange != nullptr, kUr5eFile, " lacks the site attachment_site");
  XmlNode mount;
  mount.tag = "body";
  mount.SetAttr("name", "rq_mount");
  mount.SetAttr("pos", flange->Attr("pos") ? *flange->Attr("pos") : "0 0 0");
  mount.SetAttr("quat", flange->Attr("quat") ? *flange->Attr("quat") : "1 0 0 0");
  XmlNode tcp;
  tcp.tag = "site";
  tcp.attrs = {{"name", "tcp"}, {"pos", "0 0 " + Num(kGripperTcpZ)}, {"size", "0.005"}, {"group", "4"}};
  mount.children.push_back(tcp);
  AppendChildren(mount, hand.root.Child("worldbody"));
  wrist3->children.push_back(mount);

  std::ostringstream os;
  WriteHeader(os, p);
  os << "  <default>\n"
     << "    <geom contype=\"1\" conaffinity=\"1\" condim=\"3\" friction=\"0.8 0.005 0.0001\"/>\n";
  os << Children(arm.root.Child("default"), 4) << Children(hand.root.Child("default"), 4);
  for (const auto& [name, m] : ycb) os << Children(m.root.Child("default"), 4);
  os << "  </default>\n";
  os << "  <asset>\n";
  WriteCellAssets(os, p);
  os << Children(arm.root.Child("asset"), 4) << Children(hand.root.Child("asset"), 4);
  for (const auto& [name, m] : ycb) os << Children(m.root.Child("asset"), 4);
  os << "  </asset>\n";
  os << "  <worldbody>\n";
  WriteCellWorld(os, p);
  os << WriteXml(*base, 4);
  WritePlatformAndObjects(
      os, p,
      [&](std::ostringstream& out, const ObjectPlacement& o, const std::string& indent) {
        const auto it = ycb.find(o.model.name);
        if (it == ycb.end()) {
          WritePrimitiveObject(out, o, indent);
        } else {
          out << Children(ObjectContent(it->second, o.model.mjcf), static_cast<int>(indent.size()));
        }
      },
      z_offsets);
  os << "  </worldbody>\n";
  for (const char* section : {"contact", "tendon", "equality"}) {
    if (const XmlNode* n = hand.root.Child(section)) os << WriteXml(*n, 2);
  }
  os << "  <actuator>\n"
     << Children(arm.root.Child("actuator"), 4) << Children(hand.root.Child("actuator"), 4)
     << "  </actuator>\n";
  WriteSensors(os);
  os << "</mujoco>\n";
  return os.str();
}

bool HasHighFidelityModel(const std::string& object) { return YcbFiles().count(object) > 0; }

bool HasModelFile(const ObjectModel& model) { return !model.mjcf.empty() || HasHighFidelityModel(model.name); }

}  // namespace graspkit::sim::internal

namespace graspkit::sim {

bool HasHighFidelityModel(const std::string& name) { return internal::HasHighFidelityModel(name); }

}  // namespace graspkit::sim
