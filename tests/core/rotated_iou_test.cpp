#include "graspkit/core/rotated_iou.h"

#include <random>

#include <gtest/gtest.h>

#include "graspkit/core/angles.h"

namespace graspkit {
namespace {

TEST(RotatedIoU, IdenticalIsOne) {
  const Grasp g{100, 80, 50, 20, DegToRad(33)};
  EXPECT_NEAR(RotatedIoU(g, g), 1.0, 1e-12);
}

TEST(RotatedIoU, DisjointIsZero) {
  EXPECT_EQ(RotatedIoU({0, 0, 10, 10, 0}, {100, 0, 10, 10, 0}), 0.0);
  // Close enough to pass the bounding-circle test but still apart.
  EXPECT_NEAR(RotatedIoU({0, 0, 10, 10, 0}, {10.5, 0, 10, 10, DegToRad(0.0)}), 0.0, 1e-12);
}

TEST(RotatedIoU, SquareAgainstItselfTurned45Degrees) {
  // The intersection is a regular octagon with side s(√2 − 1): area 2(√2 − 1)s².
  const double s = 10.0;
  const double inter = 2.0 * (std::sqrt(2.0) - 1.0) * s * s;
  const double expected = inter / (2 * s * s - inter);
  EXPECT_NEAR(RotatedIoU({0, 0, s, s, 0}, {0, 0, s, s, DegToRad(45)}), expected, 1e-12);
}

TEST(RotatedIoU, KnownPartialOverlap) {
  // Two 10×10 axis-aligned squares offset by 5 px in x: intersection 50, union 150.
  EXPECT_NEAR(RotatedIoU({0, 0, 10, 10, 0}, {5, 0, 10, 10, 0}), 1.0 / 3.0, 1e-12);
  // Offset by (5, 5): intersection 25, union 175.
  EXPECT_NEAR(RotatedIoU({0, 0, 10, 10, 0}, {5, 5, 10, 10, 0}), 25.0 / 175.0, 1e-12);
  // A 20×2 bar crossing a 2×20 bar (a cross): intersection 4, union 76.
  EXPECT_NEAR(RotatedIoU({0, 0, 20, 2, 0}, {0, 0, 20, 2, DegToRad(90)}), 4.0 / 76.0, 1e-12);
  // One rectangle inside another: IoU = area ratio.
  EXPECT_NEAR(RotatedIoU({0, 0, 20, 20, 0.3}, {0, 0, 10, 10, 0.3}), 0.25, 1e-12);
}

TEST(RotatedIoU, SymmetricAndBounded) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> pos(0, 60), size(1, 50), ang(-kPi / 2, kPi / 2);
  for (int i = 0; i < 2000; ++i) {
    const Grasp a{pos(rng), pos(rng), size(rng), size(rng), ang(rng)};
    const Grasp b{pos(rng), pos(rng), size(rng), size(rng), ang(rng)};
    const double ab = RotatedIoU(a, b), ba = RotatedIoU(b, a);
    EXPECT_NEAR(ab, ba, 1e-9);
    EXPECT_GE(ab, 0.0);
    EXPECT_LE(ab, 1.0);
  }
}

TEST(RotatedIoU, PeriodPiInTheAngle) {
  const Grasp a{10, 10, 30, 10, DegToRad(80)};
  Grasp b = a;
  b.theta = DegToRad(80 - 180);
  EXPECT_NEAR(RotatedIoU(a, b), 1.0, 1e-9);
}

TEST(RotatedIoU, DegenerateIsZero) {
  EXPECT_EQ(RotatedIoU({0, 0, 0, 10, 0}, {0, 0, 10, 10, 0}), 0.0);
}

// Found by fuzz/rotated_iou_fuzz.cpp (fuzz/regressions/rotated_iou/sliver_iou_1_vs_0): a sliver
// 3.4e125 px long and 8.1e-320 px wide lost every digit of its clipped points, and the overlap
// came out as a's whole area one way round and 0 the other.
TEST(RotatedIoU, AbsurdSliverIsNearZeroAndSymmetric) {
  const Grasp a{100, 80, 40, 20, 0.3};
  const Grasp b{0, 1.4e-312, 3.4e125, 8.1e-320, 0.297};
  EXPECT_LE(RotatedIoU(a, b), 1e-9);
  EXPECT_NEAR(RotatedIoU(a, b), RotatedIoU(b, a), 1e-9);
  // huge_sliver_iou_0.0013_vs_0: area 6e5, but 3.2e-58 px wide; it was 0.0013 one way, 0 the other.
  const Grasp c{100, 0, 1.9e63, 3.2e-58, -3.1e275};
  EXPECT_LE(RotatedIoU(a, c), 1e-9);
  EXPECT_NEAR(RotatedIoU(a, c), RotatedIoU(c, a), 1e-9);
  // far_centres_1_vs_0: two ordinary rectangles 2.3e77 px from the origin, where a double has no
  // sub-pixel digits left; beyond kMaxIoUSide_px they overlap nothing, either way round.
  const Grasp d{2.3e77, 0, 80, 40, 0.2}, e{2.3e77, 0, 80, 40, 0.2};
  EXPECT_EQ(RotatedIoU(d, e), 0.0);
  EXPECT_EQ(RotatedIoU(e, d), 0.0);
  const Grasp f{1e7, -1e7, 80, 40, 0.2};
  EXPECT_NEAR(RotatedIoU(f, f), 1.0, 1e-6);  // the largest centre still computed
}

}  // namespace
}  // namespace graspkit
