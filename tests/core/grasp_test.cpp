#include "graspkit/core/grasp.h"

#include <random>

#include <gtest/gtest.h>

#include "graspkit/core/angles.h"

namespace graspkit {
namespace {

TEST(Angles, WrapHalfPiRangeAndPeriod) {
  EXPECT_DOUBLE_EQ(WrapHalfPi(0.0), 0.0);
  EXPECT_DOUBLE_EQ(WrapHalfPi(kPi / 2), -kPi / 2);  // [−π/2, π/2): +π/2 maps to −π/2
  EXPECT_DOUBLE_EQ(WrapHalfPi(-kPi / 2), -kPi / 2);
  EXPECT_NEAR(WrapHalfPi(kPi + 0.2), 0.2, 1e-12);
  EXPECT_NEAR(WrapHalfPi(-3 * kPi + 0.2), 0.2, 1e-12);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-20, 20);
  for (int i = 0; i < 1000; ++i) {
    const double w = WrapHalfPi(u(rng));
    EXPECT_GE(w, -kPi / 2);
    EXPECT_LT(w, kPi / 2);
  }
}

TEST(Angles, DistanceIsModuloPi) {
  EXPECT_NEAR(GraspAngleDistance(DegToRad(89), DegToRad(-89)), DegToRad(2), 1e-12);
  EXPECT_NEAR(GraspAngleDistance(DegToRad(10), DegToRad(190)), 0.0, 1e-12);
  EXPECT_NEAR(GraspAngleDistance(DegToRad(0), DegToRad(90)), DegToRad(90), 1e-12);
  EXPECT_NEAR(WrapPi(3 * kPi / 2), -kPi / 2, 1e-12);
}

TEST(Grasp, CornersOfAnAxisAlignedGrasp) {
  const Grasp g{100, 50, 40, 10, 0.0};
  const Corners c = g.ToCorners();
  // Opening along +x, jaw along +y (down on screen).
  EXPECT_TRUE(c[0].isApprox(Eigen::Vector2d(80, 45)));
  EXPECT_TRUE(c[1].isApprox(Eigen::Vector2d(120, 45)));
  EXPECT_TRUE(c[2].isApprox(Eigen::Vector2d(120, 55)));
  EXPECT_TRUE(c[3].isApprox(Eigen::Vector2d(80, 55)));
}

TEST(Grasp, ThetaIsCounterClockwiseOnScreen) {
  // First edge goes right and up on screen (y decreases): θ = +45°.
  const Corners c{Eigen::Vector2d(0, 10), Eigen::Vector2d(10, 0), Eigen::Vector2d(15, 5),
                  Eigen::Vector2d(5, 15)};
  const Grasp g = Grasp::FromCorners(c);
  EXPECT_NEAR(RadToDeg(g.theta), 45.0, 1e-9);
  EXPECT_NEAR(g.w, std::sqrt(200.0), 1e-9);
  EXPECT_NEAR(g.h, std::sqrt(50.0), 1e-9);
  EXPECT_NEAR(g.x, 7.5, 1e-12);
  EXPECT_NEAR(g.y, 7.5, 1e-12);
}

TEST(Grasp, CornersRoundTrip) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> pos(0, 640), size(1, 120), ang(-kPi / 2, kPi / 2);
  for (int i = 0; i < 500; ++i) {
    const Grasp g{pos(rng), pos(rng), size(rng), size(rng), ang(rng)};
    const Grasp r = Grasp::FromCorners(g.ToCorners());
    EXPECT_NEAR(r.x, g.x, 1e-9);
    EXPECT_NEAR(r.y, g.y, 1e-9);
    EXPECT_NEAR(r.w, g.w, 1e-9);
    EXPECT_NEAR(r.h, g.h, 1e-9);
    EXPECT_NEAR(GraspAngleDistance(r.theta, g.theta), 0.0, 1e-9);
  }
}

TEST(Grasp, ReversedOpeningEdgeIsTheSameGrasp) {
  // Starting the corners at the opposite jaw turns the first edge by 180°: same θ modulo π.
  const Grasp g{50, 60, 30, 12, DegToRad(20)};
  Corners c = g.ToCorners();
  const Corners turned{c[2], c[3], c[0], c[1]};
  EXPECT_NEAR(GraspAngleDistance(Grasp::FromCorners(turned).theta, g.theta), 0.0, 1e-12);
}

TEST(Grasp, NonFiniteCornerIsRejectedWithItsIndex) {
  Corners c{Eigen::Vector2d(0, 0), Eigen::Vector2d(1, 0), Eigen::Vector2d(1, NAN), Eigen::Vector2d(0, 1)};
  try {
    Grasp::FromCorners(c);
    FAIL() << "expected an exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("corner 2"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace graspkit
