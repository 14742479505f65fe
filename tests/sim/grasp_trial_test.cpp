#include "graspkit/sim/grasp_trial.h"

#include <gtest/gtest.h>

#include "graspkit/core/angles.h"
#include "graspkit/core/grasp_pose.h"
#include "graspkit/sim/grasp_source.h"

namespace graspkit::sim {
namespace {

// A 12 × 4 × 5 cm box, 0.3 kg.
SceneParams BoxScene(bool fixed, double yaw) {
  SceneParams p;
  ObjectPlacement o;
  o.model = BoxObject("box", {0.06, 0.02, 0.025}, 0.3);
  o.x_m = 0.03;
  o.y_m = -0.02;
  o.yaw_rad = yaw;
  o.fixed = fixed;
  p.objects.push_back(o);
  return p;
}

GripperPose PoseOf(const Scene& scene, const GraspCandidate& c) {
  return GraspToBaseAtDepth(c.grasp, *c.depth_m, scene.camera(), scene.X_BC());
}

TEST(GraspTrial, GripperClosesOnABoxAndHoldsItLifted) {
  Scene scene(BoxScene(false, 0.5));
  scene.Settle(0.2);
  const GraspCandidate c = OracleGrasp(scene, 0);
  // The oracle grasps across the box's 4 cm side at its centre.
  EXPECT_NEAR(GraspAngleDistance(c.grasp.theta, 0.5 + kPi / 2), 0.0, 1e-6);
  const GraspTrialResult r = RunGraspTrial(scene, 0, PoseOf(scene, c));
  EXPECT_EQ(r.outcome, TrialOutcome::kSuccess) << r.message;
  EXPECT_TRUE(static_cast<bool>(r));
  EXPECT_GT(r.min_lift_during_hold_m, 0.09);  // lifted 10 cm and held there for 1 s
  EXPECT_NEAR(scene.GripperOpening(), 0.04, 0.002);
  EXPECT_LT(r.tcp_error_at_grasp_m, 1e-3);
  EXPECT_EQ(r.mujoco_warnings, 0);
  EXPECT_EQ(r.log.size(), static_cast<size_t>(r.physics_steps));
  // At the end the platform carries only itself: the box hangs in the gripper.
  EXPECT_NEAR(r.log.back().wrench.force_N.z(), 2.0 * 9.81, 0.05);
}

TEST(GraspTrial, AlignedGraspOfASymmetricBoxGivesNearZeroZTorque) {
  double peak[2];
  for (int k = 0; k < 2; ++k) {
    Scene scene(BoxScene(true, 0.5));
    OracleParams op;
    op.angle_offset_rad = DegToRad(k == 0 ? 0.0 : 20.0);
    const GraspCandidate c = OracleGrasp(scene, 0, op);
    GraspTrialParams tp;
    tp.lift = false;
    const GraspTrialResult r = RunGraspTrial(scene, 0, PoseOf(scene, c), tp);
    EXPECT_EQ(r.outcome, TrialOutcome::kSuccess) << r.message;
    peak[k] = ZTorqueStats(r.log, r.close_start_s).peak_abs_mz_nm;
  }
  EXPECT_LT(peak[0], 0.01);  // N·m
  EXPECT_GT(peak[1], 0.3);
  EXPECT_GT(peak[1], 20 * peak[0]);
}

TEST(GraspTrial, UnreachablePlacementIsReported) {
  SceneParams p;
  p.platform.half_size_m = {0.6, 0.2};
  p.camera_offset_m = {0.45, 0.0};
  ObjectPlacement o;
  o.model = BuiltinObject("glasses_case");
  o.x_m = 0.5;  // 0.95 m from the base: beyond the UR5's reach
  p.objects.push_back(o);
  Scene scene(p);
  const JointVector q0 = scene.ArmPositions();
  const GraspCandidate c = OracleGrasp(scene, 0);
  const GraspTrialResult r = RunGraspTrial(scene, 0, PoseOf(scene, c));
  EXPECT_EQ(r.outcome, TrialOutcome::kUnreachable);
  EXPECT_NE(r.message.find("no IK solution for the pre-grasp pose at (0.95"), std::string::npos) << r.message;
  EXPECT_TRUE(scene.ArmPositions().isApprox(q0));  // nothing moved
}

TEST(GraspTrial, BadArgumentsThrow) {
  Scene scene(BoxScene(false, 0.0));
  const GraspCandidate c = OracleGrasp(scene, 0);
  GripperPose pose = PoseOf(scene, c);
  EXPECT_THROW(RunGraspTrial(scene, 1, pose), std::invalid_argument);
  GraspTrialParams tp;
  tp.hold_s = -1;
  EXPECT_THROW(RunGraspTrial(scene, 0, pose, tp), std::invalid_argument);
  pose.X_BG.linear() = Eigen::Matrix3d::Identity();  // approaching upwards
  EXPECT_THROW(RunGraspTrial(scene, 0, pose), std::invalid_argument);
  EXPECT_THROW(OracleGrasp(scene, 3), std::invalid_argument);
}

TEST(GraspSource, DetectorNeedsABackend) {
  DetectorSourceParams p;
  p.model = "stage1.pt";
  try {
    MakeDetectorGraspSource(p);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no detector backend for model 'stage1.pt'"),
              std::string::npos)
        << e.what();
  }
  const auto oracle = MakeOracleGraspSource();
  EXPECT_EQ(oracle->name(), "oracle");
  EXPECT_EQ(oracle->variants(), std::vector<std::string>{"oracle"});
  EXPECT_FALSE(oracle->needs_image());
}

}  // namespace
}  // namespace graspkit::sim
