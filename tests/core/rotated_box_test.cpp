#include "graspkit/core/rotated_box.h"

#include <cmath>
#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "error_of.h"
#include "graspkit/core/angles.h"

namespace graspkit {
namespace {
using test::ErrorOf;
using ::testing::HasSubstr;

// atan(4/3) in degrees: the slope of the 3-4-5 triangles the hand-made boxes are built from.
const double kAtan43Deg = RadToDeg(std::atan(4.0 / 3.0));

Corners Quad(double x1, double y1, double x2, double y2, double x3, double y3, double x4, double y4) {
  return {Eigen::Vector2d(x1, y1), Eigen::Vector2d(x2, y2), Eigen::Vector2d(x3, y3), Eigen::Vector2d(x4, y4)};
}

TEST(Eq7To10, LongSecondSideIsEq9) {
  // A1A2 = (4, 3): L1 = 5; A2A3 = (−6, 8): L2 = 10 > L1. α = atan(|8 / −6|).
  EXPECT_NEAR(Eq7To10AngleDeg(Quad(0, 0, 4, 3, -2, 11, -6, 8)), kAtan43Deg, 1e-12);
}

TEST(Eq7To10, LongFirstSideIsEq10) {
  // A1A2 = (8, 6): L1 = 10; A2A3 = (−3, 4): L2 = 5 < L1. θ2 = 90° + atan(|4 / −3|).
  EXPECT_NEAR(Eq7To10AngleDeg(Quad(0, 0, 8, 6, 5, 10, -3, 4)), 90.0 + kAtan43Deg, 1e-12);
}

TEST(Eq7To10, VerticalSecondSide) {
  // x2 = x3: the case the paper leaves out.
  EXPECT_EQ(Eq7To10AngleDeg(Quad(0, 0, 10, 0, 10, 30, 0, 30)), 90.0);  // L2 = 30 > L1 = 10
  EXPECT_EQ(Eq7To10AngleDeg(Quad(0, 0, 10, 0, 10, 5, 0, 5)), 0.0);     // L2 = 5 < L1 = 10
  // The limits agree with the neighbouring boxes (0° ≡ 180°).
  const RotatedBox tall{0, 0, 10, 30, DegToRad(1e-6)}, wide{0, 0, 30, 10, DegToRad(1e-6)};
  EXPECT_NEAR(Eq7To10AngleDeg(tall.ToCorners()), 90.0, 1e-5);
  EXPECT_NEAR(AngleDifferenceMod180Deg(Eq7To10AngleDeg(wide.ToCorners()), 0.0), 0.0, 1e-5);
}

TEST(Eq7To10, SquareFollowsEq10) {
  EXPECT_NEAR(Eq7To10AngleDeg(Quad(0, 0, 4, 3, 1, 7, -3, 4)), 90.0 + kAtan43Deg, 1e-12);
  EXPECT_EQ(Eq7To10AngleDeg(Quad(0, 0, 10, 0, 10, 10, 0, 10)), 0.0);
  // Corners computed from (w = h, θ) have lengths equal only up to rounding: still eq 10.
  // A2A3 runs along (sin 20°, cos 20°): α = 70°.
  const RotatedBox square{50, 40, 30, 30, DegToRad(20)};
  EXPECT_NEAR(Eq7To10AngleDeg(square.ToCorners()), 160.0, 1e-9);
}

TEST(Eq7To10, RangeAndNonFiniteCorners) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> pos(0, 640), size(1, 100), ang(-kPi / 2, kPi / 2);
  for (int i = 0; i < 500; ++i) {
    const double t =
        Eq7To10AngleDeg(RotatedBox{pos(rng), pos(rng), size(rng), size(rng), ang(rng)}.ToCorners());
    EXPECT_GE(t, 0.0);
    EXPECT_LT(t, 180.0);
  }
  Corners c = Quad(0, 0, 4, 3, -2, 11, -6, 8);
  c[2].y() = std::nan("");
  EXPECT_THAT(ErrorOf<std::invalid_argument>([&] { Eq7To10AngleDeg(c); }),
              HasSubstr("corner A3 is not finite"));
}

TEST(Eq7To10, IsTheLongSideAsAnUnsignedSlope) {
  // Cross-check with FineAngleDeg: eqs 9-10 give the long side's direction up to a mirror image
  // about the x axis (the slope's sign is dropped); the long side is 90° from the short one.
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> pos(0, 640), size(1, 100), ang(-kPi / 2, kPi / 2);
  for (int i = 0; i < 500; ++i) {
    const RotatedBox b{pos(rng), pos(rng), size(rng), size(rng), ang(rng)};
    if (std::abs(b.w - b.h) < 1e-3) continue;
    const double long_side = FineAngleDeg(b) + 90.0;
    const double eq = Eq7To10AngleDeg(b.ToCorners());
    const double off =
        std::min(AngleDifferenceMod180Deg(eq, long_side), AngleDifferenceMod180Deg(eq, -long_side));
    EXPECT_NEAR(off, 0.0, 1e-7) << "box " << b.w << " x " << b.h << " at " << RadToDeg(b.theta) << " deg";
  }
}

TEST(FineAngle, IsTheShortSidesDirection) {
  EXPECT_NEAR(FineAngleDeg({0, 0, 20, 60, DegToRad(30)}), 30.0, 1e-12);   // w short: θ itself
  EXPECT_NEAR(FineAngleDeg({0, 0, 60, 20, DegToRad(30)}), -60.0, 1e-12);  // h short: θ + 90°
  EXPECT_NEAR(FineAngleDeg({0, 0, 60, 20, 0.0}), -90.0, 1e-12);           // +90° wraps to −90°
  EXPECT_NEAR(FineAngleDeg({0, 0, 30, 30, DegToRad(10)}), -80.0, 1e-12);  // square: the h side
}

TEST(FineAngle, WrapsAtNinetyDegrees) {
  // Either side of the wrap: the values stay in [−90°, 90°) and are 1° apart modulo 180°.
  const double below = FineAngleDeg({0, 0, 60, 20, DegToRad(-0.5)});  // h side at 89.5°
  const double above = FineAngleDeg({0, 0, 60, 20, DegToRad(0.5)});   // h side at 90.5° ≡ −89.5°
  EXPECT_NEAR(below, 89.5, 1e-9);
  EXPECT_NEAR(above, -89.5, 1e-9);
  EXPECT_NEAR(AngleDifferenceMod180Deg(below, above), 1.0, 1e-9);
  EXPECT_NEAR(FineAngleDeg({0, 0, 20, 60, -kPi / 2}), -90.0, 1e-12);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> size(1, 100), ang(-kPi / 2, kPi / 2);
  for (int i = 0; i < 500; ++i) {
    const double a = FineAngleDeg({0, 0, size(rng), size(rng), ang(rng)});
    EXPECT_GE(a, -90.0);
    EXPECT_LT(a, 90.0);
  }
}

TEST(AngleDifference, IsModulo180) {
  EXPECT_NEAR(AngleDifferenceMod180Deg(89, -89), 2.0, 1e-12);
  EXPECT_NEAR(AngleDifferenceMod180Deg(-89, 89), 2.0, 1e-12);
  EXPECT_NEAR(AngleDifferenceMod180Deg(10, 190), 0.0, 1e-12);
  EXPECT_NEAR(AngleDifferenceMod180Deg(0, 90), 90.0, 1e-12);
  EXPECT_NEAR(AngleDifferenceMod180Deg(-85, 88), 7.0, 1e-12);
  EXPECT_NEAR(AngleDifferenceMod180Deg(30, 45), 15.0, 1e-12);
}

TEST(FuseAngles, FusesWithinToleranceWithTheCentreInside) {
  // Short side (w) along 34°: θ2 = 34°, 6° from θ1 = 40°.
  const RotatedBox box{100, 100, 20, 80, DegToRad(34)};
  const AngleFusion f = FuseAngles(40.0, 105, 95, box, 10.0);
  EXPECT_TRUE(f.fused);
  EXPECT_TRUE(f.centre_inside);
  EXPECT_NEAR(f.theta_deg, 34.0, 1e-12);
  EXPECT_NEAR(f.difference_deg, 6.0, 1e-12);
  EXPECT_TRUE(FuseAngles(44.0, 100, 100, box, 10.0).fused);  // exactly T
}

TEST(FuseAngles, KeepsTheta1WhenTheCentreIsOutside) {
  const RotatedBox box{100, 100, 20, 80, DegToRad(34)};
  const AngleFusion f = FuseAngles(40.0, 200, 100, box, 10.0);
  EXPECT_FALSE(f.fused);
  EXPECT_FALSE(f.centre_inside);
  EXPECT_NEAR(f.theta_deg, 40.0, 1e-12);
  EXPECT_NEAR(f.difference_deg, 6.0, 1e-12);
}

TEST(FuseAngles, KeepsTheta1WhenTheAnglesDisagree) {
  const RotatedBox box{100, 100, 20, 80, DegToRad(34)};
  const AngleFusion f = FuseAngles(50.0, 100, 100, box, 10.0);  // 16° > T
  EXPECT_FALSE(f.fused);
  EXPECT_TRUE(f.centre_inside);
  EXPECT_NEAR(f.theta_deg, 50.0, 1e-12);
  EXPECT_NEAR(f.difference_deg, 16.0, 1e-12);
}

TEST(FuseAngles, AcrossTheWrap) {
  // θ2 = 88° (short side w), θ1 = −85°: 7° apart modulo 180°.
  const RotatedBox box{50, 50, 10, 40, DegToRad(88)};
  const AngleFusion f = FuseAngles(-85.0, 50, 50, box, 10.0);
  EXPECT_TRUE(f.fused);
  EXPECT_NEAR(f.difference_deg, 7.0, 1e-12);
  EXPECT_NEAR(f.theta_deg, 88.0, 1e-12);
}

TEST(FuseAngles, NoBoxIsTheta1) {
  const AngleFusion f = FuseAngles(25.0, 10, 10, std::nullopt, 10.0);
  EXPECT_FALSE(f.fused);
  EXPECT_FALSE(f.centre_inside);
  EXPECT_EQ(f.theta_deg, 25.0);
  EXPECT_EQ(f.difference_deg, 0.0);
  EXPECT_NEAR(FuseAngles(95.0, 10, 10, std::nullopt, 10.0).theta_deg, -85.0, 1e-12);  // wrapped
}

TEST(FuseAngles, RejectsBadArguments) {
  EXPECT_THAT(ErrorOf<std::invalid_argument>([] { FuseAngles(0, 0, 0, std::nullopt, -1.0); }),
              HasSubstr("tolerance T must be finite and >= 0 degrees, got -1"));
  EXPECT_THROW(FuseAngles(0, 0, 0, std::nullopt, std::nan("")), std::invalid_argument);
  EXPECT_THAT(ErrorOf<std::invalid_argument>([] { FuseAngles(std::nan(""), 0, 0, std::nullopt, 10); }),
              HasSubstr("theta1 is not finite"));
  EXPECT_THAT(ErrorOf<std::invalid_argument>([] {
                FuseAngles(0, 0, 0, RotatedBox{0, 0, -1, 5, 0}, 10);
              }),
              HasSubstr("w -1"));
}

TEST(RotatedBox, ContainsAxisAligned) {
  const RotatedBox b{100, 50, 40, 10, -kPi / 2};  // the w side runs along the image's y axis
  EXPECT_TRUE(b.Contains(100, 50));
  EXPECT_TRUE(b.Contains(100, 69));
  EXPECT_TRUE(b.Contains(104, 50));
  EXPECT_TRUE(b.Contains(105, 70));  // a corner
  EXPECT_FALSE(b.Contains(106, 50));
  EXPECT_FALSE(b.Contains(100, 71));
}

TEST(RotatedBox, ContainsRotated) {
  const RotatedBox b{0, 0, 20, 4, DegToRad(45)};  // w along (cos 45°, −sin 45°): right and up on screen
  const double s = std::sqrt(0.5);
  EXPECT_TRUE(b.Contains(9 * s, -9 * s));
  EXPECT_FALSE(b.Contains(9 * s, 9 * s));  // 9 px along the h side, which is 4 px long
  EXPECT_FALSE(b.Contains(11 * s, -11 * s));
  for (const Eigen::Vector2d& c : b.ToCorners()) EXPECT_TRUE(b.Contains(c.x(), c.y()));
  // Property: the corners pulled 1 % towards the centre are in, pushed 1 % out are not.
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> pos(0, 640), size(2, 100), ang(-kPi / 2, kPi / 2);
  for (int i = 0; i < 200; ++i) {
    const RotatedBox r{pos(rng), pos(rng), size(rng), size(rng), ang(rng)};
    const Eigen::Vector2d c(r.x, r.y);
    for (const Eigen::Vector2d& k : r.ToCorners()) {
      const Eigen::Vector2d in = c + 0.99 * (k - c), out = c + 1.01 * (k - c);
      EXPECT_TRUE(r.Contains(in.x(), in.y()));
      EXPECT_FALSE(r.Contains(out.x(), out.y()));
    }
  }
}

TEST(RotatedBox, CornersFollowGraspsConvention) {
  const RotatedBox b{100, 50, 40, 10, 0.0};
  const Corners c = b.ToCorners();
  EXPECT_TRUE(c[0].isApprox(Eigen::Vector2d(80, 45)));
  EXPECT_TRUE(c[1].isApprox(Eigen::Vector2d(120, 45)));
  EXPECT_TRUE(c[2].isApprox(Eigen::Vector2d(120, 55)));
  EXPECT_TRUE(c[3].isApprox(Eigen::Vector2d(80, 55)));
  // θ = +45°: A1 → A2 goes right and up on screen (y decreases), length w.
  const Corners t = RotatedBox{0, 0, 10, 4, DegToRad(45)}.ToCorners();
  const Eigen::Vector2d e = t[1] - t[0];
  EXPECT_NEAR(RadToDeg(std::atan2(-e.y(), e.x())), 45.0, 1e-12);
  EXPECT_NEAR(e.norm(), 10.0, 1e-12);
  EXPECT_NEAR((t[2] - t[1]).norm(), 4.0, 1e-12);
  // The same corners as the grasp with the same five numbers.
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> pos(0, 640), size(1, 100), ang(-kPi / 2, kPi / 2);
  for (int i = 0; i < 200; ++i) {
    const Grasp g{pos(rng), pos(rng), size(rng), size(rng), ang(rng)};
    const Corners gc = g.ToCorners(), bc = RotatedBox{g.x, g.y, g.w, g.h, g.theta}.ToCorners();
    for (int k = 0; k < 4; ++k) EXPECT_TRUE(gc[k].isApprox(bc[k], 1e-12)) << k;
  }
}

TEST(RotatedBox, AreaAndFiniteness) {
  EXPECT_EQ((RotatedBox{0, 0, 3, 4, 0}.Area()), 12.0);
  EXPECT_TRUE((RotatedBox{0, 0, 3, 4, 0}.IsFinite()));
  EXPECT_FALSE((RotatedBox{0, std::nan(""), 3, 4, 0}.IsFinite()));
  EXPECT_FALSE((RotatedBox{0, 0, 3, 4, INFINITY}.IsFinite()));
}

TEST(WithAngle, ReplacesAndWraps) {
  const Grasp g = WithAngleDeg({10, 20, 30, 15, 0.3, 0.9}, 100.0);
  EXPECT_NEAR(RadToDeg(g.theta), -80.0, 1e-12);
  EXPECT_EQ(g.x, 10);
  EXPECT_EQ(g.w, 30);
  EXPECT_EQ(g.score, 0.9);
}

}  // namespace
}  // namespace graspkit
