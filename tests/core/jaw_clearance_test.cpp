#include "graspkit/core/jaw_clearance.h"

#include <cmath>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "error_of.h"
#include "graspkit/core/angles.h"

namespace graspkit {
namespace {

using test::ErrorOf;

// 200 × 160 pixels, f = 500 px: at 0.65 m a millimetre is 0.77 px.
const CameraIntrinsics kK{500.0, 500.0, 100.0, 80.0, 200, 160, {}};
constexpr double kTable = 0.70;  // camera to table top
constexpr double kBoxTop = 0.65;  // a 5 cm box

// A hand-made depth image: the table everywhere, blocks at chosen depths.
struct DepthImage {
  std::vector<float> d = std::vector<float>(kK.width * kK.height, static_cast<float>(kTable));
  // Metric rectangle about the image centre at depth `z_m` (pixels whose centre lies inside).
  void Block(double x0_m, double x1_m, double y0_m, double y1_m, double z_m, float value) {
    for (int v = 0; v < kK.height; ++v) {
      for (int u = 0; u < kK.width; ++u) {
        const double x = (u - kK.cx) * z_m / kK.fx, y = (v - kK.cy) * z_m / kK.fy;
        if (x >= x0_m && x <= x1_m && y >= y0_m && y <= y1_m) d[v * kK.width + u] = value;
      }
    }
  }
  void Box(double x0_m, double x1_m, double y0_m, double y1_m, double z_m) {
    Block(x0_m, x1_m, y0_m, y1_m, z_m, static_cast<float>(z_m));
  }
  DepthImageView view() const { return {d.data(), kK.width, kK.height, 0}; }
};

JawClearanceParams Gripper() {
  JawClearanceParams p;  // the 2F-85's numbers (Scene::jaw_width_m and friends give them in sim)
  p.max_fingertip_depth_m = kTable - 0.003;
  return p;
}

// A 4 cm box at the image centre, grasped across x (θ = 0): w = 4 cm at the box top.
Grasp BoxGrasp(double theta = 0.0) { return {kK.cx, kK.cy, 0.04 * kK.fx / kBoxTop, 0.022 * kK.fy / kBoxTop, theta}; }

DepthImage BoxOnTable() {
  DepthImage img;
  img.Box(-0.02, 0.02, -0.02, 0.02, kBoxTop);
  return img;
}

TEST(JawClearance, ABoxBetweenFreeJawsIsClear) {
  const DepthImage img = BoxOnTable();
  const JawClearance r = CheckJawClearance(BoxGrasp(), img.view(), kK, Gripper());
  EXPECT_TRUE(r.clear()) << r.reason;
  EXPECT_TRUE(r.reason.empty());
  EXPECT_EQ(r.jaw[0], JawFootprint::kFree);
  EXPECT_EQ(r.jaw[1], JawFootprint::kFree);
  EXPECT_TRUE(r.object_between);
  EXPECT_NEAR(r.centre_depth_m, kBoxTop, 1e-6);
  EXPECT_NEAR(r.fingertip_depth_m, kBoxTop + 0.015 + 0.019, 1e-6);
  EXPECT_NEAR(r.open_m, 0.04 + 0.03, 1e-6);
}

TEST(JawClearance, ANeighbourUnderOneJawBlocksThatSide) {
  DepthImage img = BoxOnTable();
  // A neighbour 4 cm tall where the +x jaw lands (jaws at ±3.5 cm .. ±4.3 cm).
  img.Box(0.033, 0.06, -0.03, 0.03, 0.66);
  const JawClearance r = CheckJawClearance(BoxGrasp(), img.view(), kK, Gripper());
  EXPECT_FALSE(r.clear());
  EXPECT_EQ(r.jaw[0], JawFootprint::kFree);
  EXPECT_EQ(r.jaw[1], JawFootprint::kBlocked);
  EXPECT_NE(r.reason.find("the +x jaw lands on something 24 mm above the fingertips"), std::string::npos)
      << r.reason;

  // Turned a quarter: the side follows the opening direction.
  Grasp g = BoxGrasp();
  g.theta = -kPi / 2;  // opening direction (0, 1): +x_G points down the image
  DepthImage below = BoxOnTable();
  below.Box(-0.03, 0.03, 0.033, 0.06, 0.66);  // the neighbour below the box in the image
  const JawClearance r2 = CheckJawClearance(g, below.view(), kK, Gripper());
  EXPECT_EQ(r2.jaw[0], JawFootprint::kFree);
  EXPECT_EQ(r2.jaw[1], JawFootprint::kBlocked) << r2.reason;
  g.theta = kPi / 2 - 1e-9;  // opening direction (0, −1): the neighbour is under −x now
  const JawClearance r3 = CheckJawClearance(g, below.view(), kK, Gripper());
  EXPECT_EQ(r3.jaw[0], JawFootprint::kBlocked) << r3.reason;
  EXPECT_EQ(r3.jaw[1], JawFootprint::kFree);
}

TEST(JawClearance, ARaisedEdgeOfTheTargetBlocksTheJaw) {
  // A box lying tilted: its far edge rises 3 cm above the centre, under the −x jaw.
  DepthImage img = BoxOnTable();
  img.Box(-0.045, -0.033, -0.02, 0.02, kBoxTop - 0.03);
  const JawClearance r = CheckJawClearance(BoxGrasp(), img.view(), kK, Gripper());
  EXPECT_EQ(r.jaw[0], JawFootprint::kBlocked);
  EXPECT_NE(r.reason.find("the -x jaw"), std::string::npos) << r.reason;
}

TEST(JawClearance, AnEmptyClosingLineClosesOnAir) {
  DepthImage img = BoxOnTable();
  Grasp g = BoxGrasp();
  g.x += 0.08 * kK.fx / kTable;  // 8 cm beside the box, on the bare table
  const JawClearance r = CheckJawClearance(g, img.view(), kK, Gripper());
  EXPECT_FALSE(r.clear());
  EXPECT_FALSE(r.object_between);
  EXPECT_EQ(r.jaw[0], JawFootprint::kFree);
  EXPECT_EQ(r.jaw[1], JawFootprint::kFree);
  // The fingertips stop at the floor, 3 mm above the table.
  EXPECT_NEAR(r.fingertip_depth_m, kTable - 0.003, 1e-9);
  EXPECT_NE(r.reason.find("close on air"), std::string::npos) << r.reason;
}

TEST(JawClearance, MissingDepthIsIgnoredButAFootprintWithoutAnyIsUnknown) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  // Holes and NaN in the inner half of the +x footprint (3.5 .. 4.3 cm): the rest is table, so
  // it stays free.
  DepthImage holes = BoxOnTable();
  holes.Block(0.03, 0.039, -0.02, 0.0, kBoxTop, 0.0f);
  holes.Block(0.03, 0.039, 0.0, 0.02, kBoxTop, nan);
  JawClearance r = CheckJawClearance(BoxGrasp(), holes.view(), kK, Gripper());
  EXPECT_EQ(r.jaw[1], JawFootprint::kFree);
  EXPECT_TRUE(r.clear()) << r.reason;

  // All of it missing: unknown, which is not clear.
  holes.Block(0.03, 0.05, -0.02, 0.02, kBoxTop, 0.0f);
  r = CheckJawClearance(BoxGrasp(), holes.view(), kK, Gripper());
  EXPECT_EQ(r.jaw[1], JawFootprint::kUnknown);
  EXPECT_FALSE(r.clear());
  EXPECT_EQ(r.reason, "no valid depth under the +x jaw");

  // No depth at the centre: nothing can be judged.
  DepthImage centre = BoxOnTable();
  centre.Block(-0.01, 0.01, -0.01, 0.01, kBoxTop, 0.0f);
  r = CheckJawClearance(BoxGrasp(), centre.view(), kK, Gripper());
  EXPECT_FALSE(r.clear());
  EXPECT_EQ(r.reason, "no valid depth at the grasp centre");
}

TEST(JawClearance, AGraspWiderThanTheGripperDoesNotFit) {
  const DepthImage img = BoxOnTable();
  Grasp g = BoxGrasp();
  g.w = 0.10 * kK.fx / kBoxTop;
  const JawClearance r = CheckJawClearance(g, img.view(), kK, Gripper());
  EXPECT_FALSE(r.fits);
  EXPECT_FALSE(r.clear());
  EXPECT_EQ(r.reason, "the grasp's opening 100 mm is wider than the gripper's 85 mm");
}

TEST(JawClearance, BadInputIsNamed) {
  const DepthImage img = BoxOnTable();
  JawClearanceParams p = Gripper();
  p.finger_thickness_m = 0;
  EXPECT_EQ(ErrorOf<std::invalid_argument>([&] { CheckJawClearance(BoxGrasp(), img.view(), kK, p); }),
            "jaw check: finger thickness must be > 0 m, got 0");
  p = Gripper();
  p.min_between_fraction = 1.5;
  EXPECT_EQ(ErrorOf<std::invalid_argument>([&] { CheckJawClearance(BoxGrasp(), img.view(), kK, p); }),
            "jaw check: min between fraction must be in (0, 1], got 1.5");
  DepthImageView small = img.view();
  small.width = 10;
  EXPECT_EQ(ErrorOf<std::invalid_argument>([&] { CheckJawClearance(BoxGrasp(), small, kK, Gripper()); }),
            "jaw check: depth image is 10x160 but the intrinsics say 200x160");
  Grasp g = BoxGrasp();
  g.w = 0;
  EXPECT_NE(ErrorOf<std::invalid_argument>([&] { CheckJawClearance(g, img.view(), kK, Gripper()); })
                .find("jaw check: grasp width and height must be > 0, got w=0"),
            std::string::npos);
}

}  // namespace
}  // namespace graspkit
