#pragma once
// Helpers shared by the kinematics tests.
#include <algorithm>
#include <cmath>
#include <random>

#include "graspkit/core/angles.h"
#include "graspkit/core/kinematics/robot_model.h"

namespace graspkit::test {

// Uniform random joints within the model's limits.
inline JointVector RandomJoints(std::mt19937& rng, const RobotModel& model) {
  JointVector q;
  for (int i = 0; i < 6; ++i) {
    q[i] = std::uniform_real_distribution<double>(model.lower_limits()[i], model.upper_limits()[i])(rng);
  }
  return q;
}

// Largest joint difference modulo 2π, radians.
inline double WrappedDistance(const JointVector& a, const JointVector& b) {
  double d = 0.0;
  for (int i = 0; i < 6; ++i) d = std::max(d, std::abs(WrapPi(a[i] - b[i])));
  return d;
}

}  // namespace graspkit::test
