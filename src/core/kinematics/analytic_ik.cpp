#include "graspkit/core/kinematics/analytic_ik.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "graspkit/core/angles.h"
#include "graspkit/core/error.h"
#include "graspkit/core/kinematics/fast_math.h"
#include "graspkit/core/rotation.h"

namespace graspkit {
namespace {

// A cosine this far beyond ±1 is clamped (the pose sits on a singular boundary); beyond it the
// branch does not exist.
constexpr double kCosineSlack = 1e-9;
// |sin q5| below this is the wrist singularity.
constexpr double kWristSingular = 1e-10;

// X_{i−1,i} of one standard DH row at the joint angle θ (offset included) with c = cos θ,
// s = sin θ.
Eigen::Isometry3d DhTransform(const DhRow& row, double ca, double sa, double c, double s) {
  Eigen::Isometry3d X;
  X.linear() << c, -s * ca, s * sa, s, c * ca, -c * sa, 0.0, sa, ca;
  X.translation() << row.a * c, row.a * s, row.d;
  X.makeAffine();
  return X;
}

// Clamps a cosine or sine within the slack; false when it is out of range.
bool ClampUnit(double* v) {
  if (!(std::abs(*v) <= 1.0 + kCosineSlack)) return false;
  *v = std::clamp(*v, -1.0, 1.0);
  return true;
}

// WrapPi for the few turns the closed form produces, without fmod.
double WrapSmallPi(double a) {
  while (a >= kPi) a -= 2.0 * kPi;
  while (a < -kPi) a += 2.0 * kPi;
  return a;
}

bool PoseMatches(const Eigen::Isometry3d& X_a, const Eigen::Isometry3d& X_b) {
  // ‖R_a − R_b‖_F = 2√2·|sin(θ/2)| ≈ √2·θ for the angle θ between them.
  return (X_a.translation() - X_b.translation()).norm() <= kAnalyticIkPositionTolerance_m &&
         (X_a.linear() - X_b.linear()).norm() <= std::sqrt(2.0) * kAnalyticIkOrientationTolerance_rad;
}

void CheckArgs(const RobotModel& model, const Eigen::Isometry3d& X_BT) {
  GRASPKIT_CHECK_ARG(model.has_ur_geometry(), "analytic IK needs the UR geometry (alpha = [pi/2, 0, 0, "
                                              "pi/2, -pi/2, 0], a1 = a4 = a5 = a6 = 0, d2 = d3 = 0); robot '",
                     model.name(), "' does not have it");
  GRASPKIT_CHECK_ARG(IsRotation(X_BT.linear(), 1e-6) && X_BT.translation().allFinite(),
                     "target pose X_BT is not a finite rigid transform");
}

}  // namespace

int AnalyticIkBranches(const RobotModel& model, const Eigen::Isometry3d& X_BT, const JointVector& q_ref,
                       std::array<JointVector, 8>* solutions) {
  const auto& dh = model.dh();
  const auto& ca = model.cos_alpha();
  const auto& sa = model.sin_alpha();
  const double a2 = dh[1].a, a3 = dh[2].a, d4 = dh[3].d, d6 = dh[5].d;

  const Eigen::Isometry3d X_B6 = X_BT * model.X_FT().inverse(Eigen::Isometry);
  const Eigen::Matrix3d& R06 = X_B6.linear();
  const Eigen::Vector3d p06 = X_B6.translation();
  // The wrist centre (origin of frame 5) sits d6 behind the flange along its z axis.
  const Eigen::Vector3d p05 = p06 - d6 * R06.col(2);

  // q1: joint 2's axis z1 = (s1, −c1, 0) must pass at distance d4 from the wrist centre,
  // p05x·s1 − p05y·c1 = d4, i.e. r·sin(θ1 − φ) = d4.
  const double r = std::hypot(p05.x(), p05.y());
  if (r == 0.0) return 0;
  double s = d4 / r;
  if (!ClampUnit(&s)) return 0;
  const double phi = fast_math::Atan2(p05.y(), p05.x());
  const double theta1[2] = {phi + std::asin(s), phi + kPi - std::asin(s)};

  std::array<JointVector, 8> candidates;
  int n_candidates = 0;
  for (const double th1 : theta1) {
    double s1, c1;
    fast_math::SinCos(th1, &s1, &c1);
    // q5: the flange's offset from the wrist centre along z1 is d6·cos θ5.
    double c5 = (p06.x() * s1 - p06.y() * c1 - d4) / d6;
    if (!ClampUnit(&c5)) continue;
    const double acos5 = std::acos(c5), sin_acos5 = std::sqrt(1.0 - c5 * c5);
    const Eigen::Isometry3d X_10 = DhTransform(dh[0], ca[0], sa[0], c1, s1).inverse(Eigen::Isometry);
    // z1 seen in frame 6 is (cos θ6·sin θ5, −sin θ6·sin θ5, cos θ5).
    const double zx = R06(0, 0) * s1 - R06(1, 0) * c1;
    const double zy = R06(0, 1) * s1 - R06(1, 1) * c1;
    for (const double sign5 : {1.0, -1.0}) {
      const double th5 = sign5 * acos5, s5 = sign5 * sin_acos5;
      double th6 = q_ref[5] + dh[5].theta_offset;  // free at the wrist singularity
      if (sin_acos5 > kWristSingular) th6 = fast_math::Atan2(-sign5 * zy, sign5 * zx);
      double s6, c6;
      fast_math::SinCos(th6, &s6, &c6);
      // The planar 3R arm (joints 2-4) must realise X_14 = X_01⁻¹ · X_06 · (X_45 · X_56)⁻¹.
      const Eigen::Isometry3d X_46 =
          DhTransform(dh[4], ca[4], sa[4], c5, s5) * DhTransform(dh[5], ca[5], sa[5], c6, s6);
      const Eigen::Isometry3d X_14 = X_10 * X_B6 * X_46.inverse(Eigen::Isometry);
      const double x = X_14.translation().x(), y = X_14.translation().y();
      double c3 = (x * x + y * y - a2 * a2 - a3 * a3) / (2.0 * a2 * a3);
      if (!ClampUnit(&c3)) continue;
      const double acos3 = std::acos(c3), sin_acos3 = std::sqrt(1.0 - c3 * c3);
      const double th234 = fast_math::Atan2(X_14.linear()(1, 0), X_14.linear()(0, 0));
      const double phi14 = fast_math::Atan2(y, x);
      // θ2 = atan2(y, x) − atan2(a3·sin θ3, a2 + a3·cos θ3); the two elbow branches differ in the
      // sign of sin θ3 only.
      const double beta = fast_math::Atan2(a3 * sin_acos3, a2 + a3 * c3);
      for (const double sign3 : {1.0, -1.0}) {
        const double th3 = sign3 * acos3, th2 = phi14 - sign3 * beta;
        JointVector& q = candidates[n_candidates];
        q << th1, th2, th3, th234 - th2 - th3, th5, th6;
        for (int i = 0; i < 6; ++i) q[i] = WrapSmallPi(q[i] - dh[i].theta_offset);
        q = model.WrapIntoLimits(q, q_ref);
        if (model.WithinLimits(q)) ++n_candidates;
      }
    }
  }
  // Verify every candidate by forward kinematics, all in one batch.
  std::array<Eigen::Isometry3d, 8> reached;
  ForwardKinematicsBatch(model, candidates.data(), n_candidates, reached.data());
  int count = 0;
  for (int c = 0; c < n_candidates; ++c) {
    if (!PoseMatches(reached[c], X_BT)) continue;
    const JointVector& q = candidates[c];
    bool duplicate = false;
    for (int k = 0; k < count && !duplicate; ++k) {
      duplicate = ((*solutions)[k] - q).cwiseAbs().maxCoeff() < 1e-9;
    }
    if (!duplicate) (*solutions)[count++] = q;
  }
  return count;
}

std::vector<JointVector> AnalyticIk(const RobotModel& model, const Eigen::Isometry3d& X_BT) {
  CheckArgs(model, X_BT);
  std::array<JointVector, 8> branches;
  const int n = AnalyticIkBranches(model, X_BT, JointVector::Zero(), &branches);
  return {branches.begin(), branches.begin() + n};
}

std::optional<JointVector> NearestAnalyticIk(const RobotModel& model, const Eigen::Isometry3d& X_BT,
                                             const JointVector& q_current) {
  CheckArgs(model, X_BT);
  GRASPKIT_CHECK_ARG(q_current.allFinite(), "current joints must be finite, got [", q_current.transpose(),
                     "]");
  std::array<JointVector, 8> branches;
  const int n = AnalyticIkBranches(model, X_BT, q_current, &branches);
  std::optional<JointVector> best;
  double best_d = std::numeric_limits<double>::infinity();
  for (int k = 0; k < n; ++k) {
    const double d = (branches[k] - q_current).squaredNorm();
    if (d < best_d) {
      best_d = d;
      best = branches[k];
    }
  }
  return best;
}

}  // namespace graspkit
