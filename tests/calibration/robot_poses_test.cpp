// poses.json: the rotation conventions, joints against forward kinematics, and the strict errors.
#include "graspkit/calibration/robot_poses.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "graspkit/calibration/hand_eye.h"
#include "graspkit/core/error.h"
#include "error_of.h"

namespace graspkit::calibration {
namespace {

using test::ErrorOf;

using nlohmann::json;

json Views(json views, const std::string& robot = "") {
  json j = {{"views", std::move(views)}};
  if (!robot.empty()) j["robot"] = robot;
  return j;
}

TEST(RobotPosesFromJson, EveryRotationConventionGivesTheSamePose) {
  const Eigen::AngleAxisd a(1.9, Eigen::Vector3d(0.3, -0.5, 0.8).normalized());
  const Eigen::Vector3d rv = a.angle() * a.axis();
  const Eigen::Quaterniond q(a);
  const json views = json::array({
      {{"image", "a.png"},
       {"position_m", {0.4, -0.1, 0.3}},
       {"rotation_vector_rad", {rv.x(), rv.y(), rv.z()}}},
      {{"image", "b.png"},
       {"position_m", {0.4, -0.1, 0.3}},
       {"quaternion_wxyz", {q.w(), q.x(), q.y(), q.z()}}},
      {{"image", "c.png"},
       {"position_m", {0.4, -0.1, 0.3}},
       {"quaternion_xyzw", {q.x(), q.y(), q.z(), q.w()}}},
      {{"image", "d.png"},
       {"position_m", {0.4, -0.1, 0.3}},
       {"quaternion_xyzw", {1.0005 * q.x(), 1.0005 * q.y(), 1.0005 * q.z(), 1.0005 * q.w()}}},
  });
  const std::vector<RobotPoseView> poses = RobotPosesFromJson(Views(views));
  ASSERT_EQ(poses.size(), 4u);
  for (const RobotPoseView& p : poses) {
    EXPECT_TRUE(p.X_BF.linear().isApprox(a.toRotationMatrix(), 1e-12)) << p.image;
    EXPECT_TRUE(p.X_BF.translation().isApprox(Eigen::Vector3d(0.4, -0.1, 0.3))) << p.image;
    EXPECT_FALSE(p.joints.has_value());
  }
  EXPECT_EQ(poses[2].image, "c.png");
  const std::vector<RobotPoseView> zero = RobotPosesFromJson(
      Views({{{"image", "z.png"}, {"position_m", {0, 0, 0}}, {"rotation_vector_rad", {0, 0, 0}}}}));
  EXPECT_TRUE(zero[0].X_BF.isApprox(Eigen::Isometry3d::Identity()));
}

TEST(RobotPosesFromJson, JointsGiveTheFlangeByForwardKinematicsAndMustAgreeWithAPose) {
  JointVector q;
  q << 0.3, -1.2, 1.4, -1.8, -1.5, 0.7;
  for (const std::string robot : {"ur5", "ur5e"}) {
    const Eigen::Isometry3d X_BF = ForwardKinematics(RobotModel::FromName(robot), q);
    RobotPoseView v{"a.png", X_BF, q};
    // The writer's file reads back: pose and joints agree.
    const std::vector<RobotPoseView> back = RobotPosesFromJson(RobotPosesToJson({v}, robot));
    ASSERT_EQ(back.size(), 1u);
    EXPECT_TRUE(back[0].X_BF.isApprox(X_BF, 1e-12));
    ASSERT_TRUE(back[0].joints.has_value());
    EXPECT_EQ(*back[0].joints, q);
    // Joints alone.
    const json only =
        Views({{{"image", "a.png"}, {"joints_rad", std::vector<double>(q.data(), q.data() + 6)}}}, robot);
    EXPECT_TRUE(RobotPosesFromJson(only)[0].X_BF.isApprox(X_BF, 1e-12));
  }
  // A TCP 15 cm along the flange's z instead of the flange.
  const Eigen::Isometry3d X_BF = ForwardKinematics(RobotModel::Ur5(), q);
  RobotPoseView tcp{"a.png", X_BF * Eigen::Translation3d(0, 0, 0.15), q};
  const std::string e = ErrorOf([&] { RobotPosesFromJson(RobotPosesToJson({tcp}, "ur5")); });
  EXPECT_NE(
      e.find(
          "robot poses: views[0] (\"a.png\"): the pose disagrees with the forward kinematics of joints_rad "
          "(ur5) by 150"),
      std::string::npos)
      << e;
  // The same joints read as a UR5e disagree too; the override picks the robot.
  const json as_ur5 = RobotPosesToJson({RobotPoseView{"a.png", X_BF, q}}, "ur5");
  EXPECT_THROW(RobotPosesFromJson(as_ur5, std::string("ur5e")), DataError);
  EXPECT_NO_THROW(RobotPosesFromJson(as_ur5, std::string("ur5")));
  EXPECT_THROW(RobotPosesFromJson(as_ur5, std::string("ur10")), std::invalid_argument);
  // Joints need a robot.
  json no_robot = as_ur5;
  no_robot.erase("robot");
  EXPECT_NE(ErrorOf([&] { RobotPosesFromJson(no_robot); }).find("gives joints_rad but no robot is named"),
            std::string::npos);
  EXPECT_EQ(ErrorOf([&] { RobotPosesFromJson(Views(as_ur5["views"], "ur10")); }),
            "robot poses: key \"robot\": unknown robot 'ur10', expected ur5 or ur5e");
}

TEST(RobotPosesFromJson, StrictErrorsNameTheViewAndTheKey) {
  const json p = {0.4, 0.0, 0.3};
  const json r = {0.0, 3.1, 0.0};
  EXPECT_EQ(ErrorOf([&] {
              RobotPosesFromJson(
                  Views({{{"image", "a.png"}, {"position_m", p}, {"rotation_vector_rad", r}, {"tcp", 1}}}));
            }),
            "robot poses: views[0] (\"a.png\"): unknown key \"tcp\"");
  EXPECT_EQ(ErrorOf([&] {
              RobotPosesFromJson({{"views", json::array()}, {"robt", "ur5"}});
            }),
            "robot poses: unknown key \"robt\"");
  EXPECT_EQ(ErrorOf([&] {
              RobotPosesFromJson(
                  Views({{{"image", "a.png"}, {"position_m", {0.4, 0.0}}, {"rotation_vector_rad", r}}}));
            }),
            "robot poses: views[0] (\"a.png\"): key \"position_m\" must hold 3 numbers, got 2");
  EXPECT_EQ(ErrorOf([&] {
              RobotPosesFromJson(Views({{{"image", "a.png"}, {"position_m", p}}}));
            }),
            "robot poses: views[0] (\"a.png\"): position_m needs a rotation (rotation_vector_rad, "
            "quaternion_wxyz or "
            "quaternion_xyzw)");
  EXPECT_EQ(ErrorOf([&] {
              RobotPosesFromJson(Views({{{"image", "a.png"}, {"rotation_vector_rad", r}}}));
            }),
            "robot poses: views[0] (\"a.png\"): a rotation needs position_m");
  EXPECT_EQ(ErrorOf([&] {
              RobotPosesFromJson(Views({{{"image", "a.png"},
                                         {"position_m", p},
                                         {"rotation_vector_rad", r},
                                         {"quaternion_wxyz", {1, 0, 0, 0}}}}));
            }),
            "robot poses: views[0] (\"a.png\") gives 2 rotations; give exactly one of rotation_vector_rad, "
            "quaternion_wxyz, quaternion_xyzw");
  EXPECT_EQ(ErrorOf([&] {
              RobotPosesFromJson(
                  Views({{{"image", "a.png"}, {"position_m", p}, {"quaternion_wxyz", {1, 0, 0.1, 0}}}}));
            }),
            "robot poses: views[0] (\"a.png\"): key \"quaternion_wxyz\" must have norm 1 (within 1e-3), got "
            "1.00499");
  EXPECT_EQ(ErrorOf([&] {
              RobotPosesFromJson(Views({{{"image", "a.png"}}}));
            }),
            "robot poses: views[0] (\"a.png\") gives neither a flange pose (position_m and a rotation) nor "
            "joints_rad");
  EXPECT_EQ(ErrorOf([&] {
              RobotPosesFromJson(Views({{{"position_m", p}, {"rotation_vector_rad", r}}}));
            }),
            "robot poses: views[0]: missing key \"image\"");
  EXPECT_EQ(
      ErrorOf([&] {
        RobotPosesFromJson(Views({{{"image", "a.png"}, {"position_m", p}, {"rotation_vector_rad", r}},
                                  {{"image", "a.png"}, {"position_m", p}, {"rotation_vector_rad", r}}}));
      }),
      "robot poses: views[1]: image \"a.png\" is listed twice");
  EXPECT_EQ(ErrorOf([&] {
              RobotPosesFromJson(Views({{{"image", "a.png"}, {"joints_rad", {1, 2, 3}}}}, "ur5"));
            }),
            "robot poses: views[0] (\"a.png\"): key \"joints_rad\" must hold 6 numbers, got 3");
  EXPECT_EQ(ErrorOf([&] { RobotPosesFromJson(Views(json::array())); }),
            "robot poses: key \"views\" holds no views");
  EXPECT_EQ(ErrorOf([&] { RobotPosesFromJson(json::object()); }), "robot poses: missing key \"views\"");
  EXPECT_THROW(RobotPosesFromJson(
                   Views({{{"image", "a.png"}, {"position_m", {"x", 0, 0}}, {"rotation_vector_rad", r}}})),
               DataError);
}

}  // namespace
}  // namespace graspkit::calibration
