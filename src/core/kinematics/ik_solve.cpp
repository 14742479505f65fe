#include "graspkit/core/kinematics/ik_solve.h"

#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "graspkit/core/error.h"
#include "graspkit/core/kinematics/analytic_ik.h"
#include "graspkit/core/rotation.h"
#include "graspkit/core/text.h"

namespace graspkit {
namespace {

std::string JointsText(const JointVector& q) {
  std::ostringstream os;
  os << '[';
  for (int i = 0; i < 6; ++i) os << (i ? ", " : "") << q[i];
  os << ']';
  return os.str();
}

}  // namespace

const char* ToString(IkSolver solver) {
  switch (solver) {
    case IkSolver::kAnalytic:
      return "analytic";
    case IkSolver::kGaNewton:
      return "ga-newton";
    case IkSolver::kNewton:
      return "newton";
  }
  return "unknown";
}

IkSolver ParseIkSolver(const std::string& name) {
  for (const IkSolver s : kIkSolvers) {
    if (name == ToString(s)) return s;
  }
  throw std::invalid_argument("unknown IK solver \"" + name + "\": expected analytic, ga-newton or newton");
}

Eigen::Isometry3d ParseToolPose(const std::string& text, const std::string& what, bool degrees) {
  const std::vector<double> v = ParseNumbers(
      text, what, 6, degrees ? "\"x y z roll pitch yaw\" (m, deg)" : "\"x y z roll pitch yaw\" (m, rad)");
  const double k = degrees ? kPi / 180.0 : 1.0;
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() << v[0], v[1], v[2];
  X.linear() = RotationFromRpy(k * v[3], k * v[4], k * v[5]);
  return X;
}

void IkTolerances::Validate() const {
  GRASPKIT_CHECK_ARG(position_m >= 0.0, "IkTolerances::position_m must be >= 0, got ", position_m);
  GRASPKIT_CHECK_ARG(orientation_rad >= 0.0, "IkTolerances::orientation_rad must be >= 0, got ",
                     orientation_rad);
  GRASPKIT_CHECK_ARG(joint_limit_rad >= 0.0, "IkTolerances::joint_limit_rad must be >= 0, got ",
                     joint_limit_rad);
}

IkCheck CheckIkSolution(const RobotModel& model, const Eigen::Isometry3d& X_BT, const JointVector& q,
                        const IkTolerances& tolerances) {
  tolerances.Validate();
  IkCheck c;
  if (!q.allFinite()) {
    c.position_m = c.orientation_rad = std::numeric_limits<double>::infinity();
    return c;
  }
  const Eigen::Isometry3d X = ForwardKinematics(model, q);
  c.position_m = (X.translation() - X_BT.translation()).norm();
  c.orientation_rad = RotationDistance(X.linear(), X_BT.linear());
  c.within_limits = model.WithinLimits(q, tolerances.joint_limit_rad);
  c.ok = c.position_m <= tolerances.position_m && c.orientation_rad <= tolerances.orientation_rad &&
         c.within_limits;
  return c;
}

IkSolveResult SolveIk(const RobotModel& model, const Eigen::Isometry3d& X_BT, const IkRequest& request) {
  GRASPKIT_CHECK_ARG(IsRotation(X_BT.linear(), 1e-6) && X_BT.translation().allFinite(),
                     "target pose X_BT is not a finite rigid transform");
  GRASPKIT_CHECK_ARG(request.q_current.allFinite(), "current joints q_current must be finite, got ",
                     JointsText(request.q_current));
  GRASPKIT_CHECK_ARG(model.WithinLimits(request.q_current), "current joints q_current lie outside the ",
                     model.name(), " joint limits, got ", JointsText(request.q_current));
  request.tolerances.Validate();

  IkSolveResult out;
  out.solver = request.solver;
  IkResult& r = out.ik;
  const auto t0 = std::chrono::steady_clock::now();
  switch (request.solver) {
    case IkSolver::kAnalytic: {
      out.branches = AnalyticIk(model, X_BT);
      const std::optional<JointVector> q = NearestAnalyticIk(model, X_BT, request.q_current);
      if (q) {
        r.status = IkStatus::kSuccess;
        r.q = *q;
      } else {
        r.status = IkStatus::kUnreachable;
        r.reason = "no closed-form branch reaches the pose within the joint limits";
      }
      break;
    }
    case IkSolver::kGaNewton:
      r = GaNewtonIk(model, X_BT, request.ga_newton);
      break;
    case IkSolver::kNewton:
      r = NewtonIk(model, X_BT, request.q_current, request.newton);
      break;
  }
  out.time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  // The closed form reports no pose error of its own.
  if (request.solver == IkSolver::kAnalytic && r)
    r.error = ComputePoseError(X_BT, ForwardKinematics(model, r.q));
  out.check = CheckIkSolution(model, X_BT, r.q, request.tolerances);
  return out;
}

}  // namespace graspkit
