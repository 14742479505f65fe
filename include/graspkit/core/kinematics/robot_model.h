#pragma once
/// @file
/// A 6-revolute-joint arm described by a standard Denavit-Hartenberg table (SPEC §6), its
/// forward kinematics and its geometric Jacobian.
///
/// Model / data split (STYLE.md, Pinocchio habit): `RobotModel` is immutable and cheap to copy;
/// the algorithms are free functions of (model, q). Every function here works on fixed-size
/// Eigen types and never allocates, so it can sit in an optimiser's inner loop.
///
/// Frames: B robot base (= DH frame 0), i = 1..6 the DH frame after joint i (6 = flange F),
/// T the tool centre point (gripper centre), X_FT the fixed flange → tool offset.
/// Standard DH: X_{i−1,i} = Rz(q_i + θ_i) · Tz(d_i) · Tx(a_i) · Rx(α_i).

#include <array>
#include <string>

#include <Eigen/Geometry>

namespace graspkit {

/// Joint angles q1..q6, radians.
using JointVector = Eigen::Matrix<double, 6, 1>;

/// One standard DH row, X_{i−1,i} = Rz(q_i + θ_i)·Tz(d_i)·Tx(a_i)·Rx(α_i). Aggregate order
/// {a, alpha, d, theta_offset}; the defaults are a row of zeros (a pure revolute joint about z).
struct DhRow {
  double a = 0.0;             ///< Link length a_i along x_i, metres. @pre finite.
  double alpha = 0.0;         ///< Link twist α_i about x_i, radians. @pre finite.
  double d = 0.0;             ///< Link offset d_i along z_{i−1}, metres. @pre finite.
  double theta_offset = 0.0;  ///< Joint-angle offset θ_i added to q_i, radians. @pre finite.
};

/// An immutable 6R arm: DH table, joint limits and the flange → tool offset.
class RobotModel {
 public:
  /// The paper's arm: UR5 (d1 = 0.089159, a2 = −0.425, a3 = −0.39225, d4 = 0.10915,
  /// d5 = 0.09465, d6 = 0.0823 m; α = [π/2, 0, 0, π/2, −π/2, 0]) with the paper's joint
  /// limits [−π, π] on every joint (§3.3; the real controller allows ±2π), no tool offset.
  static RobotModel Ur5();

  /// UR5e (d1 = 0.1625, a2 = −0.425, a3 = −0.3922, d4 = 0.1333, d5 = 0.0997, d6 = 0.0996 m)
  /// with the controller's joint limits ±2π, no tool offset.
  static RobotModel Ur5e();

  /// "ur5" or "ur5e".
  /// @throws std::invalid_argument naming the unknown robot.
  static RobotModel FromName(const std::string& name);

  /// A general arm from its DH table and joint limits, no tool offset.
  /// @pre every value finite; lower < upper on every joint; upper − lower ≤ 4π.
  /// @throws std::invalid_argument naming the first bad row or joint.
  static RobotModel FromDh(std::string name, const std::array<DhRow, 6>& dh, const JointVector& lower,
                           const JointVector& upper);

  /// The same arm with the tool offset X_FT (flange F → tool centre point T) replacing the
  /// current one.
  /// @throws std::invalid_argument when X_FT is not a finite rigid transform.
  RobotModel WithTool(const Eigen::Isometry3d& X_FT) const;

  /// The same arm with other joint limits (same preconditions as FromDh).
  RobotModel WithLimits(const JointVector& lower, const JointVector& upper) const;

  const std::array<DhRow, 6>& dh() const { return dh_; }
  const JointVector& lower_limits() const { return lower_; }
  const JointVector& upper_limits() const { return upper_; }
  const Eigen::Isometry3d& X_FT() const { return X_FT_; }
  const std::string& name() const { return name_; }

  /// cos α_i and sin α_i, precomputed for the forward kinematics.
  const std::array<double, 6>& cos_alpha() const { return cos_alpha_; }
  const std::array<double, 6>& sin_alpha() const { return sin_alpha_; }

  /// True when the table has the UR geometry the closed-form solver needs: α = [π/2, 0, 0,
  /// π/2, −π/2, 0], a1 = a4 = a5 = a6 = 0, d2 = d3 = 0, and d4, d6, a2, a3 ≠ 0.
  bool has_ur_geometry() const { return ur_geometry_; }

  /// An upper bound on the distance from B's origin to the tool centre point, metres:
  /// Σ(|a_i| + |d_i|) + |p_FT|. A target farther away is certainly unreachable.
  double reach_bound_m() const { return reach_bound_m_; }

  /// True when every q_i lies in [lower_i − tol, upper_i + tol].
  bool WithinLimits(const JointVector& q, double tol = 1e-12) const;

  /// Each q_i moved by a multiple of 2π into [lower_i, upper_i] as close to `q_ref_i` as
  /// possible (the revolute joints are periodic); a joint that no multiple brings inside is
  /// clamped to the nearer limit.
  JointVector WrapIntoLimits(const JointVector& q, const JointVector& q_ref = JointVector::Zero()) const;

 private:
  RobotModel() = default;
  void Precompute();

  std::string name_;
  std::array<DhRow, 6> dh_{};
  JointVector lower_ = JointVector::Zero();
  JointVector upper_ = JointVector::Zero();
  Eigen::Isometry3d X_FT_ = Eigen::Isometry3d::Identity();
  std::array<double, 6> cos_alpha_{};
  std::array<double, 6> sin_alpha_{};
  bool ur_geometry_ = false;
  double reach_bound_m_ = 0.0;
};

/// Forward kinematics: the tool frame T in the base B, X_BT = X_B6(q) · X_FT.
/// Allocation-free; about 0.1 µs.
Eigen::Isometry3d ForwardKinematics(const RobotModel& model, const JointVector& q);

/// Forward kinematics of `count` joint vectors in one pass, for population-based optimisers:
/// X_BT[k] = ForwardKinematics(model, q[k]) to within 1e-14. The joint recursion runs across the
/// batch in structure-of-arrays form with a branch-free polynomial sin/cos that the compiler
/// vectorises, so a pose costs a fraction of a single ForwardKinematics call. Allocation-free.
/// @pre q and X_BT point to `count` elements; |q_i| < 1e6.
void ForwardKinematicsBatch(const RobotModel& model, const JointVector* q, int count,
                            Eigen::Isometry3d* X_BT);

/// X_B0 .. X_B6 (frame i after joint i; [0] = base = identity), without the tool offset.
std::array<Eigen::Isometry3d, 7> LinkFrames(const RobotModel& model, const JointVector& q);

/// The geometric Jacobian at the tool centre point, expressed in B: rows 0-2 linear velocity
/// of T, rows 3-5 angular velocity; column i = [z_{i} × (p_BT − p_Bi); z_i] with z_i, p_Bi the
/// axis and origin of frame i = 0..5 (joint i+1 turns about z_i).
Eigen::Matrix<double, 6, 6> GeometricJacobian(const RobotModel& model, const JointVector& q);

/// X_BT and the geometric Jacobian in one pass (what a Newton step needs).
Eigen::Isometry3d ForwardKinematicsAndJacobian(const RobotModel& model, const JointVector& q,
                                               Eigen::Matrix<double, 6, 6>* J);

}  // namespace graspkit
