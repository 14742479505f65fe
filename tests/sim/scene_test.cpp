#include "graspkit/sim/scene.h"

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <random>

#include "graspkit/core/error.h"
#include "graspkit/core/kinematics/robot_model.h"

namespace graspkit::sim {
namespace {

TEST(Scene, CompilesWithEveryObject) {
  SceneParams p;
  double x = -0.2;
  for (const std::string& name : BuiltinObjectNames()) {
    ObjectPlacement o;
    o.model = BuiltinObject(name);
    o.x_m = x;
    x += 0.045;
    o.fixed = name == "hammer";
    p.objects.push_back(o);
  }
  Scene scene(p);
  EXPECT_EQ(scene.num_objects(), 9);
  EXPECT_EQ(scene.model()->nu, 8);
  EXPECT_EQ(scene.FindObject("banana"), 1);
  EXPECT_TRUE(scene.object_fixed(scene.FindObject("hammer")));
}

// Each MJCF link body is a DH frame: MuJoCo's TCP site equals the kinematics' X_BT.
TEST(Scene, ToolSiteMatchesForwardKinematics) {
  for (const RobotModel& robot : {RobotModel::Ur5(), RobotModel::Ur5e()}) {
    SceneParams p;
    p.robot = robot;
    Scene scene(p);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-3.0, 3.0);
    for (int k = 0; k < 20; ++k) {
      JointVector q;
      for (int i = 0; i < 6; ++i) q[i] = u(rng);
      scene.ResetArm(q);
      const Eigen::Isometry3d X_sim = scene.ToolPose();
      const Eigen::Isometry3d X_fk = ForwardKinematics(scene.robot(), q);
      EXPECT_LT((X_sim.translation() - X_fk.translation()).norm(), 1e-9)
          << robot.name() << " q=" << q.transpose();
      EXPECT_LT((X_sim.linear() - X_fk.linear()).norm(), 1e-9) << robot.name();
      EXPECT_TRUE(scene.ArmPositions().isApprox(q));
    }
  }
}

TEST(Scene, StartPoseRestsAndSensorWeighsThePlatform) {
  SceneParams p;
  ObjectPlacement o;
  o.model = BoxObject("box", {0.03, 0.03, 0.03}, 0.5);
  o.fixed = true;
  p.objects.push_back(o);
  Scene scene(p);
  const JointVector q0 = scene.ArmPositions();
  scene.Settle(0.5);
  EXPECT_LT((scene.ArmPositions() - q0).cwiseAbs().maxCoeff(), 1e-3);
  const Wrench w = scene.PlatformWrench();
  // Platform 2 kg + box 0.5 kg hang on the sensor.
  EXPECT_NEAR(w.force_N.z(), 2.5 * 9.81, 0.05);
  EXPECT_NEAR(w.torque_Nm.z(), 0.0, 1e-6);
}

TEST(Scene, BadObjectNameIsAClearError) {
  try {
    BuiltinObject("spoon");
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("unknown object 'spoon'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("glasses_case"), std::string::npos) << e.what();
  }
  Scene scene(SceneParams{});
  EXPECT_THROW(scene.FindObject("banana"), std::invalid_argument);
}

TEST(Scene, PlacementOffThePlatformIsAClearError) {
  SceneParams p;
  ObjectPlacement o;
  o.model = BuiltinObject("mouse");
  o.x_m = 0.6;
  p.objects.push_back(o);
  try {
    Scene scene(p);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'mouse' at (0.6, 0) m lies off the platform"), std::string::npos)
        << e.what();
  }
}

TEST(Scene, MissingAssetFolderIsAClearError) {
  SceneParams p;
  p.fidelity = SceneFidelity::kHighFidelity;
  p.asset_dir = "/nonexistent/assets/mujoco";
  try {
    Scene scene(p);
    FAIL() << "expected DataError";
  } catch (const DataError& e) {
    EXPECT_NE(
        std::string(e.what()).find("high-fidelity asset not found: /nonexistent/assets/mujoco/menagerie"),
        std::string::npos)
        << e.what();
  }
  p.asset_dir.clear();
  EXPECT_THROW(Scene{p}, std::invalid_argument);
}

// The cell as a command line names it: the arm by name, the high-fidelity models' folder.
TEST(Scene, CellSpecNamesTheArmAndTheFidelity) {
  CellSpec spec;
  spec.robot = "ur5e";
  SceneParams p = CellSceneParams(spec);
  EXPECT_EQ(p.robot.name(), RobotModel::FromName("ur5e").name());
  EXPECT_EQ(p.fidelity, SceneFidelity::kPrimitive);
  EXPECT_TRUE(p.object_set.empty());
  spec.assets = "assets";
  p = CellSceneParams(spec);
  EXPECT_EQ(p.fidelity, SceneFidelity::kHighFidelity);
  EXPECT_EQ(p.asset_dir, "assets");
  spec.robot = "ur10";
  EXPECT_THROW(CellSceneParams(spec), std::invalid_argument);
}

// The looks synth and sim clutter vary: ten draws in a fixed order, each range's ends reached
// by the ends of the draws.
TEST(Scene, CellLooksAreTenDrawsWithinTheirRanges) {
  for (const bool high : {false, true}) {
    SceneParams cell;
    int draws = 0;
    DrawCellLooks(cell, [&](double lo, double hi) {
      ++draws;
      return high ? hi : lo;
    });
    EXPECT_EQ(draws, 10);  // grey, its three tints, the light's x y z, diffuse, the headlight's two
    const double grey = high ? 0.95 : 0.5;
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(cell.platform.rgba[c], grey, 1e-12);
    EXPECT_EQ(cell.platform.rgba[3], 1.0);
    EXPECT_NEAR(cell.lighting.p_PL.x(), high ? 0.4 : -0.4, 1e-12);
    EXPECT_NEAR(cell.lighting.p_PL.z(), high ? 2.0 : 1.0, 1e-12);
    EXPECT_EQ(cell.lighting.diffuse, high ? 0.5 : 0.2);
    EXPECT_EQ(cell.lighting.headlight_ambient, high ? 0.4 : 0.15);
    EXPECT_EQ(cell.lighting.headlight_diffuse, high ? 0.4 : 0.15);
    cell.Validate();
  }
}

// MuJoCo's default error handler calls exit(); the scene's handler throws instead, so a fatal
// MuJoCo error (here a stack overflow in mj_step, from a deliberately tiny nstack) reaches the
// caller as DataError and the process goes on.
TEST(Scene, MujocoErrorsBecomeDataErrors) {
  {
    Scene scene(SceneParams{});
    EXPECT_NE(mju_user_error, nullptr);
    scene.data()->nstack = 10;  // the buffer stays as allocated; MuJoCo just may use less of it
    try {
      scene.Step(scene.start_configuration(), JointVector::Zero());
      FAIL() << "expected DataError";
    } catch (const DataError& e) {
      EXPECT_NE(std::string(e.what()).find("MuJoCo error: "), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("Stack overflow"), std::string::npos) << e.what();
    }
  }  // the broken scene is destroyed without leaking or crashing
  // MuJoCo is still usable afterwards.
  Scene scene(SceneParams{});
  const JointVector q0 = scene.ArmPositions();
  scene.Settle(0.1);
  EXPECT_LT((scene.ArmPositions() - q0).cwiseAbs().maxCoeff(), 1e-3);
}

// A clone is the scene as it is now: stepped the same way, it stays bit for bit the original,
// and it is its own (moving the copy's object leaves the original's where it is).
TEST(Scene, ACloneStepsBitForBitAsTheOriginal) {
  SceneParams p;
  ObjectPlacement o;
  o.model = BuiltinObject("banana");
  p.objects = {o};
  Scene scene(p);
  scene.Settle(0.05);
  const std::unique_ptr<Scene> copy = scene.Clone();
  EXPECT_EQ(copy->xml(), scene.xml());
  EXPECT_EQ(copy->time(), scene.time());
  const JointVector q = scene.start_configuration() + JointVector::Constant(0.02);
  for (Scene* s : {&scene, copy.get()}) {
    for (int k = 0; k < 40; ++k) s->Step(q, JointVector::Zero());
    s->CloseGripper();
    s->Settle(0.05);
  }
  EXPECT_EQ(copy->time(), scene.time());
  EXPECT_TRUE(copy->ArmPositions() == scene.ArmPositions());
  EXPECT_TRUE(copy->ToolPose().matrix() == scene.ToolPose().matrix());
  EXPECT_EQ(copy->GripperOpening(), scene.GripperOpening());
  EXPECT_TRUE(copy->ObjectPose(0).matrix() == scene.ObjectPose(0).matrix());
  EXPECT_TRUE(copy->PlatformWrench().force_N == scene.PlatformWrench().force_N);
  EXPECT_EQ(copy->WarningCount(), scene.WarningCount());
  Eigen::Isometry3d X_BO = scene.ObjectPose(0);
  X_BO.translation().x() += 0.05;
  copy->SetObjectPose(0, X_BO);
  copy->Forward();
  EXPECT_NE(copy->ObjectPose(0).translation().x(), scene.ObjectPose(0).translation().x());
}

// Whether the arm reaches its start pose depends on the whole cell: a DataError naming the
// pose, not a bad-argument error.
TEST(Scene, UnreachableStartPoseIsADataError) {
  SceneParams p;
  p.platform.p_BP = Eigen::Vector3d(1.6, 0.0, 0.10);
  try {
    Scene scene(p);
    FAIL() << "expected DataError";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("the start pose above the platform at (1.4, 0.32, 0.4)"),
              std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("out of reach of ur5"), std::string::npos) << e.what();
  }
}

// A free object goes where it is put, at rest: it falls from there as from a standstill.
TEST(Scene, SetObjectPosePutsAFreeObjectAtRest) {
  SceneParams p;
  ObjectPlacement box;
  box.model = BoxObject("box", {0.02, 0.02, 0.02}, 0.2);
  ObjectPlacement post;
  post.model = BoxObject("post", {0.02, 0.02, 0.05}, 0.5);
  post.x_m = 0.15;
  post.fixed = true;
  p.objects = {box, post};
  Scene scene(p);
  Eigen::Isometry3d X_BO = Eigen::Isometry3d::Identity();
  X_BO.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  X_BO.translation() = p.platform.p_BP + Eigen::Vector3d(0.05, -0.04, 0.2);
  // Twice: the second time the box is falling, and SetObjectPose stops it.
  for (int k = 0; k < 2; ++k) {
    scene.SetObjectPose(0, X_BO);
    scene.Forward();
    const Eigen::Isometry3d X_sim = scene.ObjectPose(0);
    EXPECT_LT((X_sim.translation() - X_BO.translation()).norm(), 1e-12) << "k=" << k;
    EXPECT_LT((X_sim.linear() - X_BO.linear()).norm(), 1e-12) << "k=" << k;
    scene.Settle(0.1);
    // Free fall from rest, semi-implicit Euler: g·dt²·n(n+1)/2 after n steps; after 50 steps
    // the poses are those of step n = 49 (MuJoCo computes them before it integrates).
    EXPECT_NEAR(X_BO.translation().z() - scene.ObjectPose(0).translation().z(), 9.81 * 0.002 * 0.002 * 1225,
                1e-9)
        << "k=" << k;
  }
  EXPECT_EQ(scene.ObjectMeshVertices(0).size(), 0u);  // primitives have no mesh
}

TEST(Scene, SetObjectPoseAndMeshVerticesNameTheBadArgument) {
  SceneParams p;
  ObjectPlacement post;
  post.model = BoxObject("post", {0.02, 0.02, 0.05}, 0.5);
  post.fixed = true;
  p.objects = {post};
  Scene scene(p);
  const Eigen::Isometry3d X_BO = scene.ObjectPose(0);
  auto message = [&](auto&& call) {
    try {
      call();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no std::invalid_argument");
  };
  EXPECT_EQ(message([&] { scene.SetObjectPose(0, X_BO); }),
            "object 'post' is fixed to the platform; only a free object can be moved");
  EXPECT_EQ(message([&] { scene.SetObjectPose(1, X_BO); }),
            "object index 1 out of range (the scene has 1 objects)");
  EXPECT_EQ(message([&] { scene.ObjectMeshVertices(-1); }),
            "object index -1 out of range (the scene has 1 objects)");
  Eigen::Isometry3d bad = X_BO;
  bad.translation().x() = std::nan("");
  EXPECT_EQ(message([&] { scene.SetObjectPose(0, bad); }), "the pose of object 'post' must be finite");
}

// The Menagerie UR5e + 2F-85 + YCB scene, from ../shared (skipped when absent).
class HighFidelityScene : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = GRASPKIT_SHARED_DIR "/assets/mujoco";
    if (!std::filesystem::exists(dir_ / "menagerie")) GTEST_SKIP() << "no MuJoCo assets at " << dir_;
  }
  std::filesystem::path dir_;
};

TEST_F(HighFidelityScene, CompilesAndFollowsTheUr5eDhTable) {
  SceneParams p;
  p.fidelity = SceneFidelity::kHighFidelity;
  p.asset_dir = dir_;
  ObjectPlacement banana;
  banana.model = BuiltinObject("banana");
  banana.fixed = true;
  ObjectPlacement mouse;
  mouse.model = BuiltinObject("mouse");
  mouse.x_m = 0.15;
  p.objects = {banana, mouse};
  Scene scene(p);
  EXPECT_EQ(scene.robot().name(), "ur5e");
  // Menagerie's link lengths differ from UR's DH table by under a millimetre each.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int k = 0; k < 10; ++k) {
    JointVector q;
    for (int i = 0; i < 6; ++i) q[i] = u(rng);
    scene.ResetArm(q);
    const Eigen::Isometry3d X_sim = scene.ToolPose();
    const Eigen::Isometry3d X_fk = ForwardKinematics(scene.robot(), q);
    EXPECT_LT((X_sim.translation() - X_fk.translation()).norm(), 5e-3) << "q=" << q.transpose();
    EXPECT_LT((X_sim.linear() - X_fk.linear()).norm(), 1e-6) << "q=" << q.transpose();
  }
  // The 2F-85's fingers as the jaw check takes them: 2f85.xml's pad box, 22 mm by 8 mm.
  EXPECT_NEAR(scene.jaw_width_m(), 0.022, 1e-9);
  EXPECT_NEAR(scene.finger_thickness_m(), 0.008, 1e-9);
  // The YCB banana rests on the platform: its lowest point at the platform top.
  scene.ResetArm(scene.start_configuration());
  EXPECT_GT(scene.ObjectPose(0).translation().z(), scene.platform_top_z() - 0.05);
}

// The scan's vertices are the object's, in O: they do not change when the object moves, and in B
// the lowest one rests on the platform as the scene placed it.
TEST_F(HighFidelityScene, MeshVerticesStayInTheObjectFrame) {
  SceneParams p;
  p.fidelity = SceneFidelity::kHighFidelity;
  p.asset_dir = dir_;
  ObjectPlacement banana;
  banana.model = BuiltinObject("banana");
  banana.yaw_rad = 0.4;
  p.objects = {banana};
  Scene scene(p);
  const std::vector<Eigen::Vector3d> p_OV = scene.ObjectMeshVertices(0);
  ASSERT_GT(p_OV.size(), 100u);
  double z_min = 1e9;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e9), hi = -lo;
  for (const Eigen::Vector3d& v : p_OV) {
    z_min = std::min(z_min, (scene.ObjectPose(0) * v).z());
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  EXPECT_NEAR(z_min, scene.platform_top_z() + 0.0005, 1e-3);
  // A YCB banana is about 0.19 m long.
  EXPECT_GT((hi - lo).maxCoeff(), 0.15);
  EXPECT_LT((hi - lo).maxCoeff(), 0.25);

  Eigen::Isometry3d X_BO = Eigen::Isometry3d::Identity();
  X_BO.linear() = Eigen::AngleAxisd(2.0, Eigen::Vector3d(1, -1, 2).normalized()).toRotationMatrix();
  X_BO.translation() = p.platform.p_BP + Eigen::Vector3d(-0.05, 0.03, 0.15);
  scene.SetObjectPose(0, X_BO);
  scene.Forward();
  const std::vector<Eigen::Vector3d> moved = scene.ObjectMeshVertices(0);
  ASSERT_EQ(moved.size(), p_OV.size());
  double worst = 0;
  for (size_t k = 0; k < p_OV.size(); ++k) worst = std::max(worst, (moved[k] - p_OV[k]).norm());
  EXPECT_LT(worst, 1e-12);
}

}  // namespace
}  // namespace graspkit::sim
