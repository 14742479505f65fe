#pragma once
/// @file
/// Angles of parallel-jaw grasps: period π (a grasp and its 180° turn are the same grasp).

#include <cmath>

namespace graspkit {

inline constexpr double kPi = 3.14159265358979323846;

/// Degrees to radians.
constexpr double DegToRad(double deg) { return deg * kPi / 180.0; }
/// Radians to degrees.
constexpr double RadToDeg(double rad) { return rad * 180.0 / kPi; }

/// Wraps an angle into [−π/2, π/2) with period π (SPEC §1: θ is periodic with period π).
/// NaN stays NaN.
inline double WrapHalfPi(double theta_rad) {
  double t = std::fmod(theta_rad + kPi / 2.0, kPi);
  if (t < 0.0) t += kPi;
  double r = t - kPi / 2.0;
  // fmod can return exactly kPi after the shift for inputs just below a multiple of π.
  return r >= kPi / 2.0 ? r - kPi : r;
}

/// Wraps an angle into [−π, π) with period 2π (joint angles).
inline double WrapPi(double angle_rad) {
  double t = std::fmod(angle_rad + kPi, 2.0 * kPi);
  if (t < 0.0) t += 2.0 * kPi;
  double r = t - kPi;
  return r >= kPi ? r - 2.0 * kPi : r;
}

/// The absolute difference of two grasp angles modulo π, in [0, π/2].
inline double GraspAngleDistance(double a_rad, double b_rad) {
  return std::abs(WrapHalfPi(a_rad - b_rad));
}

}  // namespace graspkit
