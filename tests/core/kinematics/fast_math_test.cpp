#include "graspkit/core/kinematics/fast_math.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "graspkit/core/angles.h"
#include "graspkit/core/kinematics/robot_model.h"

namespace graspkit {
namespace {

TEST(FastMath, SinCosMatchesTheCLibrary) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> wide(-100.0, 100.0), joint(-4 * kPi, 4 * kPi);
  double worst = 0.0;
  for (int k = 0; k < 200000; ++k) {
    const double x = k % 2 ? wide(rng) : joint(rng);
    double s, c;
    fast_math::SinCos(x, &s, &c);
    worst = std::max({worst, std::abs(s - std::sin(x)), std::abs(c - std::cos(x))});
  }
  EXPECT_LT(worst, 3e-16);
  // Quadrant boundaries and signs.
  for (int k = -8; k <= 8; ++k) {
    const double x = k * kPi / 2;
    double s, c;
    fast_math::SinCos(x, &s, &c);
    EXPECT_NEAR(s, std::sin(x), 1e-15) << k;
    EXPECT_NEAR(c, std::cos(x), 1e-15) << k;
  }
}

TEST(FastMath, Atan2MatchesTheCLibrary) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_real_distribution<double> scale(-30.0, 30.0);
  double worst = 0.0;
  for (int k = 0; k < 200000; ++k) {
    const double y = u(rng) * std::pow(10.0, scale(rng) / 10), x = u(rng) * std::pow(10.0, scale(rng) / 10);
    worst = std::max(worst, std::abs(fast_math::Atan2(y, x) - std::atan2(y, x)));
  }
  EXPECT_LT(worst, 5e-16);
  // Axes, diagonals and zeros.
  for (const double y : {-2.0, -1.0, -0.0, 0.0, 1.0, 3.0}) {
    for (const double x : {-5.0, -1.0, -0.0, 0.0, 1.0, 2.0}) {
      EXPECT_NEAR(fast_math::Atan2(y, x), std::atan2(y, x), 5e-16) << y << ", " << x;
    }
  }
}

TEST(FastMath, BatchForwardKinematicsMatchesTheScalarOne) {
  const RobotModel model = RobotModel::Ur5e().WithTool(Eigen::Isometry3d(
      Eigen::Translation3d(0.01, 0.0, 0.2) * Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitY())));
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-2 * kPi, 2 * kPi);
  for (const int count : {1, 7, 8, 9, 50}) {
    std::vector<JointVector> q(count);
    for (auto& v : q) {
      for (int i = 0; i < 6; ++i) v[i] = u(rng);
    }
    std::vector<Eigen::Isometry3d> X(count);
    ForwardKinematicsBatch(model, q.data(), count, X.data());
    for (int k = 0; k < count; ++k) {
      EXPECT_TRUE(X[k].matrix().isApprox(ForwardKinematics(model, q[k]).matrix(), 1e-14))
          << count << "/" << k;
    }
  }
}

}  // namespace
}  // namespace graspkit
