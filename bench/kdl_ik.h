#pragma once
/// @file
/// KDL's Newton-Raphson inverse kinematics with joint limits (`ChainIkSolverPos_NR_JL`, from
/// Debian's liborocos-kdl-dev) on a graspkit RobotModel: the baseline that `graspkit bench ik`
/// compares the paper's GA–Newton against. This is the only code that includes KDL; its headers
/// stay behind a pimpl so the command line and graspkit::core never see them.

#include <cstdint>
#include <memory>

#include <Eigen/Geometry>

#include "graspkit/core/kinematics/robot_model.h"

namespace graspkit::bench {

/// One KDL chain (DH rows as `Frame::DH` segments on `RotZ` joints, then the tool offset) with
/// its FK, pseudo-inverse velocity IK and NR_JL position IK solvers. Not thread-safe.
class KdlIk {
 public:
  /// @param max_iterations, eps KDL's NR_JL settings (its defaults: 100 iterations, 1e-6 on
  ///   every component of the pose twist).
  explicit KdlIk(const RobotModel& model, int max_iterations = 100, double eps = 1e-6);
  ~KdlIk();
  KdlIk(const KdlIk&) = delete;
  KdlIk& operator=(const KdlIk&) = delete;

  /// One NR_JL solve from `q_seed`. Writes KDL's answer to *q; true when KDL reports
  /// convergence (callers should still check the pose themselves).
  bool Solve(const Eigen::Isometry3d& X_BT, const JointVector& q_seed, JointVector* q);

  /// KDL's forward kinematics of the same chain (for cross-checking the chain).
  Eigen::Isometry3d ForwardKinematics(const JointVector& q) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace graspkit::bench
