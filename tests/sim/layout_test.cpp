// The one footprint and gap rule that synth, clutter, trials and render place objects by.
#include "graspkit/sim/layout.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "graspkit/core/angles.h"

namespace graspkit::sim {
namespace {

Footprint Rect(double hx, double hy) {
  Footprint f;
  f.half_m = Eigen::Vector2d(hx, hy);
  return f;
}

TEST(Layout, FootprintOfABoxIsItsHalfExtents) {
  const Footprint f = FootprintOf(BoxObject("box", Eigen::Vector3d(0.05, 0.02, 0.03), 0.1));
  EXPECT_NEAR(f.half_m.x(), 0.05, 1e-12);
  EXPECT_NEAR(f.half_m.y(), 0.02, 1e-12);
  EXPECT_NEAR(f.centre_O.norm(), 0.0, 1e-12);
  EXPECT_NEAR(f.area(), 0.004, 1e-12);
}

TEST(Layout, GapIsTheDistanceOfAlignedRectanglesAndSymmetric) {
  const PlacedFootprint a = PlaceFootprint(Rect(0.1, 0.05), {0, 0, 0});
  const PlacedFootprint b = PlaceFootprint(Rect(0.1, 0.05), {0.25, 0, 0});
  EXPECT_NEAR(FootprintGap(a, b), 0.05, 1e-12);
  EXPECT_NEAR(FootprintGap(b, a), 0.05, 1e-12);
  EXPECT_TRUE(KeepsGap(a, b, 0.04));
  EXPECT_FALSE(KeepsGap(a, b, 0.06));
  // Turned a quarter: the long side now along y, 0.25 - 0.1 - 0.05 apart.
  const PlacedFootprint c = PlaceFootprint(Rect(0.1, 0.05), {0.25, 0, kPi / 2});
  EXPECT_NEAR(FootprintGap(a, c), 0.10, 1e-12);
  // Overlapping: negative.
  EXPECT_LT(FootprintGap(a, PlaceFootprint(Rect(0.1, 0.05), {0.1, 0, 0.3})), 0.0);
}

TEST(Layout, PackedLayoutsKeepTheGapAndRepeatForTheSameDraws) {
  const std::vector<Footprint> fs(5, Rect(0.04, 0.02));
  PackParams p;
  p.area_half_m = Eigen::Vector2d(0.15, 0.12);
  p.gap_m = 0.02;
  p.tries_per_object = 2000;  // synth's: most random poses leave the area
  auto run = [&](std::uint32_t seed) {
    std::mt19937 g(seed);
    return PackFootprints(fs, p, [&] {
      const double u = (g() + 0.5) / 4294967296.0, v = (g() + 0.5) / 4294967296.0, w = (g() + 0.5) / 4294967296.0;
      return PlanarPose{(2 * u - 1) * 0.15, (2 * v - 1) * 0.12, (2 * w - 1) * kPi};
    });
  };
  const auto a = run(3), b = run(3);
  ASSERT_EQ(a.size(), 5u);
  std::vector<PlacedFootprint> placed;
  for (size_t i = 0; i < a.size(); ++i) {
    ASSERT_TRUE(a[i].has_value());
    EXPECT_EQ(a[i]->x_m, b[i]->x_m);
    EXPECT_EQ(a[i]->yaw_rad, b[i]->yaw_rad);
    placed.push_back(PlaceFootprint(fs[i], *a[i]));
    EXPECT_TRUE(InsideArea(placed.back(), p.area_half_m));
  }
  for (size_t i = 0; i < placed.size(); ++i)
    for (size_t j = i + 1; j < placed.size(); ++j) EXPECT_TRUE(KeepsGap(placed[i], placed[j], p.gap_m)) << i << " " << j;
}

TEST(Layout, APackThatCannotFitStopsAtTheFirstMissWhenAsked) {
  const std::vector<Footprint> fs{Rect(0.1, 0.1), Rect(0.1, 0.1), Rect(0.01, 0.01)};
  PackParams p;
  p.area_half_m = Eigen::Vector2d(0.1, 0.1);  // room for the first only
  p.tries_per_object = 20;
  int draws = 0;
  const auto centre = [&] {
    ++draws;
    return PlanarPose{0, 0, 0};
  };
  const auto all = PackFootprints(fs, p, centre);
  EXPECT_TRUE(all[0].has_value());
  EXPECT_FALSE(all[1].has_value());
  EXPECT_FALSE(all[2].has_value());  // the centre is taken
  EXPECT_EQ(draws, 1 + 20 + 20);
  p.stop_at_first_miss = true;
  draws = 0;
  const auto stopped = PackFootprints(fs, p, centre);
  EXPECT_FALSE(stopped[2].has_value());
  EXPECT_EQ(draws, 1 + 20);
}

TEST(Layout, GridIsRendersAndRejectsAPitchThatBreaksTheGap) {
  // The i-th of n cells: columns centred on x, the first row dy towards +y.
  const Eigen::Vector2d pitch(0.15, 0.12);
  EXPECT_TRUE(GridOffset(0, 1, 3, pitch).isZero());
  EXPECT_TRUE(GridOffset(0, 4, 3, pitch).isApprox(Eigen::Vector2d(-0.15, 0.12)));
  EXPECT_TRUE(GridOffset(3, 4, 3, pitch).isApprox(Eigen::Vector2d(-0.15, 0.0)));
  const std::vector<ObjectModel> models{BuiltinObject("hammer"), BuiltinObject("banana"), BuiltinObject("wrench")};
  GridParams g;
  g.origin.yaw_rad = DegToRad(30);
  g.pitch_m = Eigen::Vector2d(0.05, 0.05);
  try {
    GridLayout(models, g);
    ADD_FAILURE() << "a 5 cm pitch for the hammer was taken";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("hammer"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("banana"), std::string::npos) << e.what();
  }
  // Side by side (no pitch): every pair keeps the gap.
  g.pitch_m.reset();
  const std::vector<PlanarPose> poses = GridLayout(models, g);
  ASSERT_EQ(poses.size(), 3u);
  for (size_t i = 0; i < poses.size(); ++i) {
    for (size_t j = i + 1; j < poses.size(); ++j) {
      EXPECT_TRUE(KeepsGap(PlaceFootprint(FootprintOf(models[i]), poses[i]),
                           PlaceFootprint(FootprintOf(models[j]), poses[j]), g.gap_m));
    }
    EXPECT_DOUBLE_EQ(poses[i].yaw_rad, g.origin.yaw_rad);
  }
  // One object stands at the origin.
  g.origin.x_m = 0.03;
  EXPECT_DOUBLE_EQ(GridLayout({models[0]}, g)[0].x_m, 0.03);
  g.columns = 0;
  EXPECT_THROW(GridLayout(models, g), std::invalid_argument);
}

}  // namespace
}  // namespace graspkit::sim
