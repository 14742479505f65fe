#include "graspkit/core/kinematics/robot_model.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "graspkit/core/angles.h"
#include "graspkit/core/error.h"
#include "graspkit/core/kinematics/fast_math.h"
#include "graspkit/core/rotation.h"

namespace graspkit {
namespace {

constexpr double kTwoPi = 2.0 * kPi;

std::array<DhRow, 6> UrDh(double d1, double a2, double a3, double d4, double d5, double d6) {
  return {{{0.0, kPi / 2, d1, 0.0},
           {a2, 0.0, 0.0, 0.0},
           {a3, 0.0, 0.0, 0.0},
           {0.0, kPi / 2, d4, 0.0},
           {0.0, -kPi / 2, d5, 0.0},
           {0.0, 0.0, d6, 0.0}}};
}

void CheckLimits(const JointVector& lower, const JointVector& upper) {
  for (int i = 0; i < 6; ++i) {
    GRASPKIT_CHECK_ARG(std::isfinite(lower[i]) && std::isfinite(upper[i]) && lower[i] < upper[i],
                       "joint ", i + 1, " limits must be finite with lower < upper, got [", lower[i], ", ",
                       upper[i], "]");
    GRASPKIT_CHECK_ARG(upper[i] - lower[i] <= 2.0 * kTwoPi + 1e-9, "joint ", i + 1,
                       " range must be at most 4π, got ", upper[i] - lower[i]);
  }
}

// The recursion shared by the forward kinematics and the Jacobian: R, p hold X_B,i−1 on entry
// and X_B,i on exit. With columns (x, y, z) of R and c = cos(q + θ), s = sin(q + θ):
// R · Rz·Rx(α) = [c·x + s·y, cα·u + sα·z, −sα·u + cα·z] with u = −s·x + c·y, and the origin
// moves by d·z + a·(c·x + s·y).
inline void ApplyDh(const DhRow& row, double ca, double sa, double q, Eigen::Matrix3d& R,
                    Eigen::Vector3d& p) {
  const double th = q + row.theta_offset;
  const double c = std::cos(th), s = std::sin(th);
  const Eigen::Vector3d x = c * R.col(0) + s * R.col(1);
  const Eigen::Vector3d u = c * R.col(1) - s * R.col(0);
  const Eigen::Vector3d z = R.col(2);
  p += row.d * z + row.a * x;
  R.col(0) = x;
  R.col(1) = ca * u + sa * z;
  R.col(2) = ca * z - sa * u;
}

}  // namespace

RobotModel RobotModel::Ur5() {
  return FromDh("ur5", UrDh(0.089159, -0.425, -0.39225, 0.10915, 0.09465, 0.0823),
                JointVector::Constant(-kPi), JointVector::Constant(kPi));
}

RobotModel RobotModel::Ur5e() {
  return FromDh("ur5e", UrDh(0.1625, -0.425, -0.3922, 0.1333, 0.0997, 0.0996), JointVector::Constant(-kTwoPi),
                JointVector::Constant(kTwoPi));
}

RobotModel RobotModel::FromName(const std::string& name) {
  if (name == "ur5") return Ur5();
  if (name == "ur5e") return Ur5e();
  throw std::invalid_argument("unknown robot '" + name + "', expected ur5 or ur5e");
}

RobotModel RobotModel::FromDh(std::string name, const std::array<DhRow, 6>& dh, const JointVector& lower,
                              const JointVector& upper) {
  for (int i = 0; i < 6; ++i) {
    const DhRow& r = dh[i];
    GRASPKIT_CHECK_ARG(std::isfinite(r.a) && std::isfinite(r.alpha) && std::isfinite(r.d) &&
                           std::isfinite(r.theta_offset),
                       "DH row ", i + 1, " must be finite, got a=", r.a, " alpha=", r.alpha, " d=", r.d,
                       " theta_offset=", r.theta_offset);
  }
  CheckLimits(lower, upper);
  RobotModel m;
  m.name_ = std::move(name);
  m.dh_ = dh;
  m.lower_ = lower;
  m.upper_ = upper;
  m.Precompute();
  return m;
}

RobotModel RobotModel::WithTool(const Eigen::Isometry3d& X_FT) const {
  GRASPKIT_CHECK_ARG(IsRotation(X_FT.linear(), 1e-6) && X_FT.translation().allFinite(),
                     "tool offset X_FT is not a rigid transform (rotation not orthonormal or not finite)");
  RobotModel m = *this;
  m.X_FT_ = X_FT;
  m.Precompute();
  return m;
}

RobotModel RobotModel::WithLimits(const JointVector& lower, const JointVector& upper) const {
  CheckLimits(lower, upper);
  RobotModel m = *this;
  m.lower_ = lower;
  m.upper_ = upper;
  return m;
}

void RobotModel::Precompute() {
  reach_bound_m_ = X_FT_.translation().norm();
  for (int i = 0; i < 6; ++i) {
    cos_alpha_[i] = std::cos(dh_[i].alpha);
    sin_alpha_[i] = std::sin(dh_[i].alpha);
    // Snap the exact right angles so that cos(π/2) is 0, not 6e-17.
    if (std::abs(cos_alpha_[i]) < 1e-15) cos_alpha_[i] = 0.0;
    if (std::abs(sin_alpha_[i]) < 1e-15) sin_alpha_[i] = 0.0;
    reach_bound_m_ += std::abs(dh_[i].a) + std::abs(dh_[i].d);
  }
  constexpr double kTol = 1e-12;
  const std::array<double, 6> alpha{kPi / 2, 0.0, 0.0, kPi / 2, -kPi / 2, 0.0};
  ur_geometry_ = true;
  for (int i = 0; i < 6; ++i) {
    ur_geometry_ = ur_geometry_ && std::abs(WrapPi(dh_[i].alpha - alpha[i])) < kTol;
  }
  ur_geometry_ = ur_geometry_ && std::abs(dh_[0].a) < kTol && std::abs(dh_[3].a) < kTol &&
                 std::abs(dh_[4].a) < kTol && std::abs(dh_[5].a) < kTol && std::abs(dh_[1].d) < kTol &&
                 std::abs(dh_[2].d) < kTol && std::abs(dh_[1].a) > kTol && std::abs(dh_[2].a) > kTol &&
                 std::abs(dh_[3].d) > kTol && std::abs(dh_[5].d) > kTol;
}

bool RobotModel::WithinLimits(const JointVector& q, double tol) const {
  return (q.array() >= lower_.array() - tol).all() && (q.array() <= upper_.array() + tol).all();
}

JointVector RobotModel::WrapIntoLimits(const JointVector& q, const JointVector& q_ref) const {
  JointVector out;
  for (int i = 0; i < 6; ++i) {
    const double x = q[i];
    // Inside and within half a turn of the reference: no other turn is nearer.
    if (x >= lower_[i] && x <= upper_[i] && std::abs(x - q_ref[i]) <= kPi) {
      out[i] = x;
      continue;
    }
    const double k_min = std::ceil((lower_[i] - x) / kTwoPi);
    const double k_max = std::floor((upper_[i] - x) / kTwoPi);
    if (k_min <= k_max) {
      const double k = std::clamp(std::round((q_ref[i] - x) / kTwoPi), k_min, k_max);
      out[i] = x + k * kTwoPi;
    } else {
      // No turn brings it inside: take the nearer limit on the circle.
      const double w = WrapPi(x - lower_[i]);
      const double to_lower = std::abs(w), to_upper = std::abs(WrapPi(x - upper_[i]));
      out[i] = to_lower <= to_upper ? lower_[i] : upper_[i];
    }
  }
  return out;
}

Eigen::Isometry3d ForwardKinematics(const RobotModel& model, const JointVector& q) {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (int i = 0; i < 6; ++i) ApplyDh(model.dh()[i], model.cos_alpha()[i], model.sin_alpha()[i], q[i], R, p);
  Eigen::Isometry3d X_BT;
  X_BT.linear() = R * model.X_FT().linear();
  X_BT.translation() = p + R * model.X_FT().translation();
  X_BT.makeAffine();
  return X_BT;
}

GRASPKIT_SIMD_CLONES void ForwardKinematicsBatch(const RobotModel& model, const JointVector* q, int count,
                            Eigen::Isometry3d* X_BT) {
  // Blocks of kB poses; within a block every array runs across the poses, so the loops over b
  // below are straight-line arithmetic the compiler vectorises.
  constexpr int kB = 8;
  alignas(64) double R[9][kB], p[3][kB], th[kB], c[kB], s[kB], x[3][kB], u[3][kB];
  const Eigen::Matrix3d& R_FT = model.X_FT().linear();
  const Eigen::Vector3d& p_FT = model.X_FT().translation();
  for (int base = 0; base < count; base += kB) {
    const int nb = std::min(kB, count - base);
    for (int b = 0; b < kB; ++b) {
      for (int e = 0; e < 9; ++e) R[e][b] = (e % 4 == 0) ? 1.0 : 0.0;  // column-major identity
      p[0][b] = p[1][b] = p[2][b] = 0.0;
    }
    for (int j = 0; j < 6; ++j) {
      const DhRow& row = model.dh()[j];
      const double ca = model.cos_alpha()[j], sa = model.sin_alpha()[j];
      for (int b = 0; b < kB; ++b) th[b] = (b < nb ? q[base + b][j] : 0.0) + row.theta_offset;
      for (int b = 0; b < kB; ++b) fast_math::SinCos(th[b], &s[b], &c[b]);
      // The same update as ApplyDh, column by column: R columns are R[0..2], R[3..5], R[6..8].
      for (int k = 0; k < 3; ++k) {
        for (int b = 0; b < kB; ++b) {
          x[k][b] = c[b] * R[k][b] + s[b] * R[3 + k][b];
          u[k][b] = c[b] * R[3 + k][b] - s[b] * R[k][b];
        }
      }
      for (int k = 0; k < 3; ++k) {
        for (int b = 0; b < kB; ++b) {
          const double z = R[6 + k][b];
          p[k][b] += row.d * z + row.a * x[k][b];
          R[k][b] = x[k][b];
          R[3 + k][b] = ca * u[k][b] + sa * z;
          R[6 + k][b] = ca * z - sa * u[k][b];
        }
      }
    }
    for (int b = 0; b < nb; ++b) {
      Eigen::Matrix3d R6;
      for (int e = 0; e < 9; ++e) R6.data()[e] = R[e][b];
      Eigen::Isometry3d& X = X_BT[base + b];
      X.linear() = R6 * R_FT;
      X.translation() = Eigen::Vector3d(p[0][b], p[1][b], p[2][b]) + R6 * p_FT;
      X.makeAffine();
    }
  }
}

std::array<Eigen::Isometry3d, 7> LinkFrames(const RobotModel& model, const JointVector& q) {
  std::array<Eigen::Isometry3d, 7> X;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  X[0].setIdentity();
  for (int i = 0; i < 6; ++i) {
    ApplyDh(model.dh()[i], model.cos_alpha()[i], model.sin_alpha()[i], q[i], R, p);
    X[i + 1].linear() = R;
    X[i + 1].translation() = p;
    X[i + 1].makeAffine();
  }
  return X;
}

Eigen::Isometry3d ForwardKinematicsAndJacobian(const RobotModel& model, const JointVector& q,
                                               Eigen::Matrix<double, 6, 6>* J) {
  std::array<Eigen::Vector3d, 6> z, o;
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (int i = 0; i < 6; ++i) {
    z[i] = R.col(2);
    o[i] = p;
    ApplyDh(model.dh()[i], model.cos_alpha()[i], model.sin_alpha()[i], q[i], R, p);
  }
  Eigen::Isometry3d X_BT;
  X_BT.linear() = R * model.X_FT().linear();
  X_BT.translation() = p + R * model.X_FT().translation();
  X_BT.makeAffine();
  if (J != nullptr) {
    const Eigen::Vector3d p_BT = X_BT.translation();
    for (int i = 0; i < 6; ++i) {
      J->block<3, 1>(0, i) = z[i].cross(p_BT - o[i]);
      J->block<3, 1>(3, i) = z[i];
    }
  }
  return X_BT;
}

Eigen::Matrix<double, 6, 6> GeometricJacobian(const RobotModel& model, const JointVector& q) {
  Eigen::Matrix<double, 6, 6> J;
  ForwardKinematicsAndJacobian(model, q, &J);
  return J;
}

}  // namespace graspkit
