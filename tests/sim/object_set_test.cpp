// A folder of object folders as the cell's objects (object_set.h): what loads, what is skipped and
// why, the stand-in box, and the structured-light camera (depth_noise.h).
#include "graspkit/sim/object_set.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>

#include "graspkit/core/checksum.h"
#include "graspkit/core/error.h"
#include "graspkit/sim/depth_noise.h"
#include "graspkit/sim/layout.h"
#include "graspkit/sim/scene.h"
#include "temp_dir.h"

namespace graspkit::sim {
namespace {
namespace fs = std::filesystem;

using test::TempDir;

// An object folder in the GSO layout whose one collision mesh is a box of sides a x b x c metres
// given inline (MJCF's mesh vertex list), beside a visual mesh that weighs nothing.
void WriteBoxObject(const fs::path& dir, const std::string& name, double a, double b, double c) {
  fs::create_directories(dir / name);
  std::string v;
  for (int i = 0; i < 8; ++i) {
    v += std::to_string(i & 1 ? a : 0.0) + " " + std::to_string(i & 2 ? b : 0.0) + " " +
         std::to_string(i & 4 ? c : 0.0) + " ";
  }
  std::ofstream(dir / name / "model.xml") << "<mujoco model=\"" << name << "\">\n  <asset>\n"
                                          << "    <mesh name=\"hull\" vertex=\"" << v << "\"/>\n  </asset>\n"
                                          << "  <worldbody>\n    <body name=\"" << name << "\">\n"
                                          << "      <geom mesh=\"hull\" type=\"mesh\" contype=\"0\" conaffinity=\"0\" group=\"2\" mass=\"0\"/>\n"
                                          << "      <geom mesh=\"hull\" type=\"mesh\" group=\"3\"/>\n"
                                          << "    </body>\n  </worldbody>\n</mujoco>\n";
}

TEST(ObjectSet, LoadsWhatFitsAndNamesEverySkippedFolder) {
  TempDir tmp;
  WriteBoxObject(tmp.path(), "Small_Box", 0.04, 0.03, 0.05);
  WriteBoxObject(tmp.path(), "Wide_Tray", 0.12, 0.10, 0.02);  // 100 mm at its narrowest
  fs::create_directories(tmp.path() / "No_Model");
  fs::create_directories(tmp.path() / "Broken");
  std::ofstream(tmp.path() / "Broken" / "model.xml") << "<mujoco><worldbody><geom type=\"mesh\" mesh=\"nope\"/>";
  ObjectSetParams p;
  p.dir = tmp.path();
  const ObjectSet set = LoadObjectSet(p);
  ASSERT_EQ(set.objects.size(), 1u);
  const ObjectModel& m = set.objects[0];
  EXPECT_EQ(m.name, "small_box");
  EXPECT_EQ(m.folder, "Small_Box");
  EXPECT_EQ(m.mjcf, tmp.path() / "Small_Box" / "model.xml");
  // The stand-in: the hull's least rectangle, its height, density x volume.
  const Footprint f = FootprintOf(m);
  EXPECT_NEAR(2 * f.half_m.maxCoeff(), 0.04, 1e-4);
  EXPECT_NEAR(2 * f.half_m.minCoeff(), 0.03, 1e-4);
  EXPECT_NEAR(m.geoms.at(0).size.z() * 2, 0.05, 1e-4);
  EXPECT_NEAR(m.mass_kg(), kDefaultObjectDensity * 0.04 * 0.03 * 0.05, 1e-4);
  ASSERT_EQ(set.skipped.size(), 3u);
  std::map<std::string, std::string> why;
  for (const SkippedObject& s : set.skipped) why[s.folder] = s.reason;
  EXPECT_NE(why.at("Wide_Tray").find("100 mm across at its narrowest"), std::string::npos) << why.at("Wide_Tray");
  EXPECT_NE(why.at("No_Model").find("no model.xml"), std::string::npos);
  EXPECT_FALSE(why.at("Broken").empty());
  EXPECT_EQ(set.Find("Small_Box"), set.Find("small_box"));
}

TEST(ObjectSet, AListTakesOnlyItsFoldersAndNamesTheMissingOnes) {
  TempDir tmp;
  WriteBoxObject(tmp.path(), "A", 0.04, 0.03, 0.05);
  WriteBoxObject(tmp.path(), "B", 0.05, 0.03, 0.05);
  std::ofstream(tmp.path() / "list.txt") << "# test objects\nB\n\nGhost\n";
  ObjectSetParams p;
  p.dir = tmp.path();
  p.list_file = tmp.path() / "list.txt";
  const ObjectSet set = LoadObjectSet(p);
  ASSERT_EQ(set.names(), std::vector<std::string>{"b"});
  ASSERT_EQ(set.skipped.size(), 1u);
  EXPECT_EQ(set.skipped[0].folder, "Ghost");
  EXPECT_EQ(set.skipped[0].reason, "not in the set");
}

TEST(ObjectSet, BadSetsAreOneClearError) {
  TempDir tmp;
  ObjectSetParams p;
  p.dir = tmp.path() / "missing";
  EXPECT_THROW(
      try { LoadObjectSet(p); } catch (const DataError& e) {
        EXPECT_NE(std::string(e.what()).find("missing"), std::string::npos);
        throw;
      },
      DataError);
  p.dir = tmp.path();
  EXPECT_THROW(LoadObjectSet(p), DataError);  // empty: nothing loads
  p.density_kg_m3 = 0;
  EXPECT_THROW(LoadObjectSet(p), std::invalid_argument);
  EXPECT_EQ(ObjectNameOfFolder("3D_Dollhouse-Sink"), "3d_dollhouse_sink");
}

TEST(ObjectSet, TheCellFindsSetObjectsByNameOnly) {
  TempDir tmp;
  WriteBoxObject(tmp.path(), "Small_Box", 0.04, 0.03, 0.05);
  ObjectSetParams p;
  p.dir = tmp.path();
  SceneParams cell;
  cell.object_set = LoadObjectSet(p);
  EXPECT_EQ(CellObject(cell, "Small_Box").name, "small_box");
  EXPECT_THROW(CellObject(cell, "banana"), std::invalid_argument);
  EXPECT_EQ(CellObjectNames(cell, "all"), std::vector<std::string>{"small_box"});
  // A model file needs the high-fidelity cell.
  ObjectPlacement o;
  o.model = cell.object_set.objects[0];
  cell.objects = {o};
  EXPECT_THROW(cell.Validate(), std::invalid_argument);
}

TEST(ObjectSet, ScannedObjectsLoadIntoTheHighFidelityCell) {
  const fs::path assets = fs::path(GRASPKIT_SHARED_DIR) / "assets" / "mujoco";
  if (!fs::is_directory(assets / "gso") || !fs::is_directory(assets / "menagerie"))
    GTEST_SKIP() << "no GSO assets at " << assets;
  ObjectSetParams p;
  p.dir = assets / "gso";
  const ObjectSet set = LoadObjectSet(p);
  // 96 of the 114 at 85 mm: the rest (boxed games lying flat, saucers, tape rolls) are wider than
  // the 2F-85 can close across from above.
  EXPECT_GE(set.objects.size(), 90u);
  for (const SkippedObject& s : set.skipped) EXPECT_NE(s.reason.find("at its narrowest"), std::string::npos) << s.folder;
  SceneParams cell;
  cell.fidelity = SceneFidelity::kHighFidelity;
  cell.asset_dir = assets;
  cell.object_set = set;
  for (int i = 0; i < 2; ++i) {
    ObjectPlacement o;
    o.model = set.objects[i];
    o.x_m = -0.1 + 0.2 * i;
    cell.objects.push_back(o);
  }
  Scene scene(cell);
  scene.Settle(0.3);
  for (int i = 0; i < 2; ++i) {
    // Resting on the platform, not sunk into it nor flying.
    EXPECT_NEAR(scene.ObjectPose(i).translation().z(), scene.platform_top_z(), 0.02) << set.objects[i].folder;
  }
}

// The committed split (objects/gso-{train,test}.txt): disjoint, by the written rule, and with the
// assets at hand, every folder in exactly one list.
TEST(ObjectSplit, IsDisjointAndFollowsItsRule) {
  auto read = [](const std::string& name) {
    std::ifstream in(fs::path(GRASPKIT_SOURCE_DIR) / "objects" / name);
    std::set<std::string> out;
    for (std::string line; std::getline(in, line);)
      if (!line.empty() && line[0] != '#') out.insert(line);
    return out;
  };
  const std::set<std::string> train = read("gso-train.txt"), test = read("gso-test.txt");
  ASSERT_GE(test.size(), 10u);
  ASSERT_GE(train.size(), 50u);
  for (const std::string& n : train) {
    EXPECT_FALSE(test.count(n)) << n;
    EXPECT_NE(Crc32(n.data(), n.size()) % 5, 0u) << n;
  }
  for (const std::string& n : test) EXPECT_EQ(Crc32(n.data(), n.size()) % 5, 0u) << n;
  const fs::path gso = fs::path(GRASPKIT_SHARED_DIR) / "assets" / "mujoco" / "gso";
  if (!fs::is_directory(gso)) GTEST_SKIP() << "no GSO assets at " << gso;
  size_t folders = 0;
  for (const auto& e : fs::directory_iterator(gso)) {
    if (!e.is_directory()) continue;
    ++folders;
    EXPECT_EQ(train.count(e.path().filename().string()) + test.count(e.path().filename().string()), 1u)
        << e.path().filename();
  }
  EXPECT_EQ(folders, train.size() + test.size());
}

TEST(DepthNoise, GrowsWithRangeLosesEdgesAndRepeatsItsBytes) {
  RenderedFrame f;
  f.width = 200;
  f.height = 100;
  f.depth_m.assign(200 * 100, 0.5f);
  for (int v = 0; v < 100; ++v)
    for (int u = 100; u < 200; ++u) f.depth_m[v * 200 + u] = 1.5f;  // a step at u = 100
  RenderedFrame a = f, b = f;
  DepthNoiseParams p;
  ApplyDepthNoise(a, 615.0, p, 1, 2);
  ApplyDepthNoise(b, 615.0, p, 1, 2);
  EXPECT_EQ(a.depth_m, b.depth_m);
  auto stddev = [&](int u0, int u1) {
    double s = 0, s2 = 0;
    int n = 0;
    for (int v = 0; v < 100; ++v)
      for (int u = u0; u < u1; ++u) {
        const double z = a.depth_m[v * 200 + u];
        s += z;
        s2 += z * z;
        ++n;
      }
    return std::sqrt(s2 / n - (s / n) * (s / n));
  };
  const double near = stddev(10, 90), far = stddev(110, 190);
  EXPECT_GT(near, 0.0005);
  EXPECT_LT(near, 0.003);
  EXPECT_GT(far, 2 * near);  // σ(1.5 m) = 3.5 mm against 1.2 mm at 0.5 m, plus coarser steps
  int holes = 0;
  for (int v = 0; v < 100; ++v)
    for (int u = 97; u < 103; ++u) holes += a.depth_m[v * 200 + u] == 0.0f;
  EXPECT_GT(holes, 50);
  for (int v = 0; v < 100; ++v) EXPECT_NE(a.depth_m[v * 200 + 50], 0.0f);
  p.edge_dropout = 2;
  EXPECT_THROW(ApplyDepthNoise(a, 615.0, p, 1, 2), std::invalid_argument);
}

}  // namespace
}  // namespace graspkit::sim
