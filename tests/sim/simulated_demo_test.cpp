// The demo's object source (issue 25 item 7): on the demo's own tables the objects from the depth
// against the segmentation branch's mask, with the shipped model, measured on the simulator's truth.
#include "graspkit/benchmarks/simulated_demo.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <set>

#include "sim/egl.h"
#include "test_util.h"

namespace graspkit::sim {
namespace {

namespace fs = std::filesystem;

struct Tally {
  int scene_objects = 0;  // on the tables
  int found = 0;          // distinct scene objects that are some pipeline object's own
  int extra = 0;          // pipeline objects beyond those (fragments, or two for one object)
  int on_own = 0;         // pipeline objects with their grasp centre on their own object
  int box_over = 0;       // pipeline objects whose box covers another object
};

Tally Measure(ObjectSource source, const fs::path& dir) {
  Tally t;
  for (std::uint32_t seed = 1; seed <= 4; ++seed) {
    SimulatedDemoParams p;
    p.seed = seed;
    p.pipeline.objects = source;
    p.pipeline.model = fs::path(GRASPKIT_SOURCE_DIR) / "models" / "default.pt";
    p.pipeline.detector.threads = 2;
    p.out_dir = dir;
    const SimulatedDemoResult r = RunSimulatedDemo(p);
    std::set<std::string> owns;
    for (const DemoObject& o : r.objects) {
      if (o.own) owns.insert(*o.own);
      t.on_own += o.grasp_on_own;
      t.box_over += !o.box_covers.empty();
    }
    t.scene_objects += static_cast<int>(r.scene_objects.size());
    t.found += static_cast<int>(owns.size());
    t.extra += static_cast<int>(r.objects.size() - owns.size());
    std::printf("seed %u %s: %zu objects, %zu scene objects found\n", seed, ToString(source), r.objects.size(),
                owns.size());
  }
  std::printf("%s: %d of %d scene objects found, %d extra, %d grasps on their own object, %d boxes over another\n",
              ToString(source), t.found, t.scene_objects, t.extra, t.on_own, t.box_over);
  return t;
}

TEST(SimulatedDemo, ObjectsFromTheDepthMeasureBetterThanTheMaskOnItsTables) {
  if (!HaveEgl()) GTEST_SKIP() << "no headless EGL/OpenGL here";
  if (!fs::is_regular_file(fs::path(GRASPKIT_SOURCE_DIR) / "models" / "default.pt")) GTEST_SKIP() << "no shipped model";
  test::TempDir tmp;
  const Tally depth = Measure(ObjectSource::kDepth, tmp.path());
  const Tally mask = Measure(ObjectSource::kMask, tmp.path());
  EXPECT_GE(depth.found, mask.found);
  EXPECT_GE(depth.on_own, mask.on_own);
  EXPECT_LE(depth.box_over, mask.box_over);
  // Measured (shipped model, seeds 1-4): depth 16 of 16 found, 15 grasps on their own object, no
  // box over another; the mask 14 of 16, 12, none.
  EXPECT_EQ(depth.found, depth.scene_objects);
  EXPECT_GE(depth.on_own, depth.scene_objects - 1);
  EXPECT_EQ(depth.extra, 0);
}

}  // namespace
}  // namespace graspkit::sim
