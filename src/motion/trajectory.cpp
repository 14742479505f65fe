#include "graspkit/motion/trajectory.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "graspkit/core/error.h"
#include "graspkit/core/kinematics/analytic_ik.h"

namespace graspkit::motion {

void MotionLimits::Validate() const {
  GRASPKIT_CHECK_ARG(std::isfinite(joint_speed_radps) && joint_speed_radps > 0,
                     "joint speed must be > 0, got ", joint_speed_radps);
  GRASPKIT_CHECK_ARG(std::isfinite(joint_accel_radps2) && joint_accel_radps2 > 0,
                     "joint acceleration must be > 0, got ", joint_accel_radps2);
  GRASPKIT_CHECK_ARG(std::isfinite(linear_speed_mps) && linear_speed_mps > 0, "tool speed must be > 0, got ",
                     linear_speed_mps);
  GRASPKIT_CHECK_ARG(std::isfinite(angular_speed_radps) && angular_speed_radps > 0,
                     "tool turn rate must be > 0, got ", angular_speed_radps);
  GRASPKIT_CHECK_ARG(std::isfinite(min_duration_s) && min_duration_s >= 0,
                     "minimum move duration must be >= 0, got ", min_duration_s);
  GRASPKIT_CHECK_ARG(std::isfinite(sample_period_s) && sample_period_s > 0,
                     "IK sample period must be > 0, got ", sample_period_s);
  GRASPKIT_CHECK_ARG(std::isfinite(max_joint_step_rad) && max_joint_step_rad > 0,
                     "maximum joint step must be > 0, got ", max_joint_step_rad);
}

double QuinticScaling(double tau) {
  tau = std::clamp(tau, 0.0, 1.0);
  return tau * tau * tau * (10.0 + tau * (-15.0 + 6.0 * tau));
}

double QuinticScalingRate(double tau) {
  tau = std::clamp(tau, 0.0, 1.0);
  return 30.0 * tau * tau * (1.0 - tau) * (1.0 - tau);
}

// Peak speed of the quintic: 15/8 · Δ/T; peak acceleration: 10/√3 · Δ/T².
namespace {
constexpr double kPeakSpeed = 15.0 / 8.0;
const double kPeakAccel = 10.0 / std::sqrt(3.0);
}  // namespace

JointTrajectory::JointTrajectory(const JointVector& q_start) : end_(q_start) {
  GRASPKIT_CHECK_ARG(q_start.allFinite(), "trajectory start must be finite");
}

double JointTrajectory::AddJointMove(const JointVector& q_goal, const MotionLimits& limits) {
  limits.Validate();
  GRASPKIT_CHECK_ARG(q_goal.allFinite(), "joint move goal must be finite");
  const double delta = (q_goal - end_).cwiseAbs().maxCoeff();
  const double T = std::max({limits.min_duration_s, kPeakSpeed * delta / limits.joint_speed_radps,
                             std::sqrt(kPeakAccel * delta / limits.joint_accel_radps2)});
  Segment s;
  s.t0 = duration_;
  s.T = T;
  s.q0 = end_;
  s.q1 = q_goal;
  segments_.push_back(std::move(s));
  duration_ += T;
  end_ = q_goal;
  return T;
}

std::optional<std::string> JointTrajectory::AddStraightMove(const RobotModel& robot,
                                                            const Eigen::Isometry3d& X_BT_goal,
                                                            const MotionLimits& limits) {
  limits.Validate();
  const Eigen::Isometry3d X_from = ForwardKinematics(robot, end_);
  const Eigen::Vector3d p0 = X_from.translation(), p1 = X_BT_goal.translation();
  const Eigen::Quaterniond r0(X_from.linear()), r1(X_BT_goal.linear());
  const double angle = r0.angularDistance(r1);
  const double T = std::max({limits.min_duration_s, kPeakSpeed * (p1 - p0).norm() / limits.linear_speed_mps,
                             kPeakSpeed * angle / limits.angular_speed_radps});
  const int n = std::max(1, static_cast<int>(std::ceil(T / limits.sample_period_s)));
  Segment seg;
  seg.t0 = duration_;
  seg.T = T;
  seg.dt = T / n;
  seg.q0 = end_;
  seg.samples.reserve(n + 1);
  seg.samples.push_back(end_);
  JointVector q_prev = end_;
  for (int k = 1; k <= n; ++k) {
    const double s = QuinticScaling(static_cast<double>(k) / n);
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.translation() = p0 + s * (p1 - p0);
    X.linear() = r0.slerp(s, r1).toRotationMatrix();
    const std::optional<JointVector> q = NearestAnalyticIk(robot, X, q_prev);
    if (!q) {
      std::ostringstream os;
      os << "no IK solution at (" << X.translation().x() << ", " << X.translation().y() << ", "
         << X.translation().z() << ") m on the straight move";
      return os.str();
    }
    const double jump = (*q - q_prev).cwiseAbs().maxCoeff();
    if (jump > limits.max_joint_step_rad) {
      std::ostringstream os;
      os << "the straight move crosses a singularity or branch change (joint step " << jump << " rad at ("
         << X.translation().x() << ", " << X.translation().y() << ", " << X.translation().z() << ") m)";
      return os.str();
    }
    seg.samples.push_back(*q);
    q_prev = *q;
  }
  seg.q1 = q_prev;
  segments_.push_back(std::move(seg));
  duration_ += T;
  end_ = q_prev;
  return std::nullopt;
}

void JointTrajectory::AddHold(double duration_s) {
  GRASPKIT_CHECK_ARG(std::isfinite(duration_s) && duration_s >= 0, "hold duration must be >= 0, got ",
                     duration_s);
  Segment s;
  s.t0 = duration_;
  s.T = duration_s;
  s.q0 = s.q1 = end_;
  segments_.push_back(std::move(s));
  duration_ += duration_s;
}

void JointTrajectory::Sample(double t, JointVector* q, JointVector* qd) const {
  t = std::clamp(t, 0.0, duration_);
  const auto it = std::upper_bound(segments_.begin(), segments_.end(), t,
                                   [](double value, const Segment& s) { return value < s.t0 + s.T; });
  if (it == segments_.end()) {
    *q = end_;
    qd->setZero();
    return;
  }
  const Segment& s = *it;
  const double local = t - s.t0;
  if (s.samples.empty() && (s.T <= 0 || s.q0 == s.q1)) {  // a hold
    *q = s.q0;
    qd->setZero();
    return;
  }
  if (s.samples.empty()) {
    const double tau = local / s.T;
    *q = s.q0 + QuinticScaling(tau) * (s.q1 - s.q0);
    *qd = QuinticScalingRate(tau) / s.T * (s.q1 - s.q0);
    return;
  }
  // Straight move: linear in q between IK samples; the velocity from the neighbouring
  // differences, blended linearly, so that it is continuous.
  const int n = static_cast<int>(s.samples.size()) - 1;
  const double x = std::clamp(local / s.dt, 0.0, static_cast<double>(n));
  const int k = std::min(static_cast<int>(x), n - 1);
  const double f = x - k;
  *q = (1 - f) * s.samples[k] + f * s.samples[k + 1];
  auto vel = [&](int i) -> JointVector {
    if (i <= 0 || i >= n) return JointVector::Zero();
    return (s.samples[i + 1] - s.samples[i - 1]) / (2 * s.dt);
  };
  *qd = (1 - f) * vel(k) + f * vel(k + 1);
}

}  // namespace graspkit::motion
