#include "graspkit/benchmarks/clutter.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "error_of.h"
#include "graspkit/benchmarks/results_json.h"
#include "graspkit/core/angles.h"
#include "graspkit/core/error.h"
#include "graspkit/core/grasp_pose.h"
#include "graspkit/sim/grasp_source.h"
#include "graspkit/sim/renderer.h"
#include "sim/egl.h"

namespace graspkit::sim {
namespace {

using test::ErrorOf;

class Clutter : public ::testing::Test {
 protected:
  void SetUp() override {
    static const bool egl = HaveEgl();
    if (!egl) GTEST_SKIP() << "no headless EGL/OpenGL here";
  }
};

ClutterParams Small(int k) {
  ClutterParams p;
  p.objects = {"glasses_case", "mouse", "shampoo"};
  p.objects_per_scene = k;
  p.rounds = 1;
  p.seed = 4;
  return p;
}

// A grasp at the platform corner farthest from the objects: closes on nothing.
ClutterPlanner EmptyCornerPlanner() {
  return [](const Scene& scene, const RenderedFrame&) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (int i = 0; i < scene.num_objects(); ++i) mean += scene.ObjectCom(i) / scene.num_objects();
    const Eigen::Vector3d p_BP = scene.params().platform.p_BP;
    const Eigen::Vector3d corner =
        p_BP + Eigen::Vector3d(mean.x() > p_BP.x() ? -0.18 : 0.18, mean.y() > p_BP.y() ? -0.14 : 0.14, 0);
    const Eigen::Vector3d p_C = scene.X_BC().inverse() * corner;
    const CameraIntrinsics& K = scene.camera();
    ClutterCandidate c;
    c.grasp.x = K.fx * p_C.x() / p_C.z() + K.cx;
    c.grasp.y = K.fy * p_C.y() / p_C.z() + K.cy;
    c.grasp.w = 40;
    c.grasp.h = 20;
    c.grasp.score = 1;
    c.pose = GraspToBaseAtDepth(c.grasp, p_C.z(), K, scene.X_BC());
    ClutterProposal out;
    out.ranked.push_back(c);
    return out;
  };
}

TEST(ClutterReport, WilsonIntervalsMatchTheTextbook) {
  // Brown, Cai & DasGupta 2001, and Wilson's formula by hand.
  const ProportionInterval a = WilsonInterval(8, 10);
  EXPECT_NEAR(a.low, 0.4902, 1e-4);
  EXPECT_NEAR(a.high, 0.9433, 1e-4);
  const ProportionInterval all = WilsonInterval(20, 20);
  EXPECT_NEAR(all.low, 0.8389, 1e-4);
  EXPECT_DOUBLE_EQ(all.high, 1.0);
  EXPECT_DOUBLE_EQ(WilsonInterval(0, 0).low, 0.0);
  EXPECT_DOUBLE_EQ(WilsonInterval(0, 0).high, 1.0);
  EXPECT_THROW(WilsonInterval(3, 2), std::invalid_argument);
}

TEST(ClutterReport, FailuresAreNamedByWhatMoved) {
  ClutterStepResult s;
  s.executed = true;
  s.trial.outcome = TrialOutcome::kMissed;
  EXPECT_EQ(ClassifyClutterFailure(s), ClutterFailure::kMissed);
  s.displaced = {1};
  EXPECT_EQ(ClassifyClutterFailure(s), ClutterFailure::kCollided);
  s.trial.outcome = TrialOutcome::kDropped;
  EXPECT_EQ(ClassifyClutterFailure(s), ClutterFailure::kSlipped);
  s.trial.outcome = TrialOutcome::kUnreachable;
  EXPECT_EQ(ClassifyClutterFailure(s), ClutterFailure::kUnreachable);
  s.lifted = {0};
  EXPECT_EQ(ClassifyClutterFailure(s), ClutterFailure::kNone);
  EXPECT_STREQ(ToString(ClutterFailure::kCollided), "collided");
  EXPECT_EQ(ParseClutterVariants("refined,oracle"), (std::vector<std::string>{"refined", "oracle"}));
}

// `sim render --json`: what was written, the oracle's grasp, and the trial's outcome or null.
TEST(RenderLookJson, TrialIsNullWithoutTrialFrames) {
  RenderLookResult r;
  r.written = {"look.png"};
  r.oracle_grasp = {320, 240, 60, 20, 0.5};
  r.render_wall_s = 0.25;
  nlohmann::json j = RenderLookJson(r);
  EXPECT_EQ(j.at("written"), nlohmann::json::array({"look.png"}));
  EXPECT_DOUBLE_EQ(j.at("oracle_grasp").at("x").get<double>(), 320.0);
  EXPECT_DOUBLE_EQ(j.at("render_wall_s").get<double>(), 0.25);
  EXPECT_TRUE(j.at("trial").is_null());
  r.trial_outcome = "lifted";
  EXPECT_EQ(RenderLookJson(r).at("trial"), "lifted");
}

TEST(ClutterParams, NamesTheBadValue) {
  EXPECT_EQ(ErrorOf<std::invalid_argument>([] { ParseClutterSceneType("heap"); }),
            "unknown scene type 'heap' (expected packed or pile)");
  ClutterParams p = Small(2);
  p.objects_per_scene = 0;
  EXPECT_NE(ErrorOf<std::invalid_argument>([&] { p.Validate(); }).find("got 0"), std::string::npos);
  p.objects_per_scene = 4;
  EXPECT_NE(ErrorOf<std::invalid_argument>([&] { p.Validate(); }).find("more than the 3 objects"), std::string::npos);
  p = Small(2);
  p.objects = {"mouse", "hamer"};
  EXPECT_NE(ErrorOf<std::invalid_argument>([&] { p.Validate(); }).find("'hamer'"), std::string::npos);
  p.objects = {"mouse", "mouse"};
  EXPECT_NE(ErrorOf<std::invalid_argument>([&] { p.Validate(); }).find("twice"), std::string::npos);
  p = Small(3);
  p.packed_half_range_m = {0.03, 0.03};
  p.packed_gap_m = 0.1;
  EXPECT_NE(ErrorOf<std::invalid_argument>([&] { p.Validate(); }).find("do not fit"), std::string::npos);
}

TEST(ClutterParams, DefaultPoolIsEveryBuiltinThatFitsTheGripper) {
  const std::vector<std::string> fit = ClutterObjectNames();
  EXPECT_FALSE(fit.empty());
  for (const std::string& n : fit) EXPECT_NO_THROW(BuiltinObject(n));
  // A gripper opening 3 cm cannot close across a glasses case (6 cm wide).
  const std::vector<std::string> narrow = ClutterObjectNames(0.03);
  EXPECT_EQ(std::count(narrow.begin(), narrow.end(), "glasses_case"), 0);
}

TEST(ClutterLayout, PackedIsSeededAndSeparated) {
  ClutterParams p = Small(3);
  const auto a = ClutterLayout(p, 2), b = ClutterLayout(p, 2), c = ClutterLayout(p, 3);
  ASSERT_EQ(a.size(), 3u);
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].model.name, b[i].model.name);
    EXPECT_EQ(a[i].x_m, b[i].x_m);
    EXPECT_EQ(a[i].yaw_rad, b[i].yaw_rad);
  }
  EXPECT_NE(a[0].x_m, c[0].x_m);
}

TEST_F(Clutter, ThePileSettlesOnThePlatform) {
  ClutterParams p = Small(3);
  p.scene_type = ClutterSceneType::kPile;
  const auto scene = BuildClutterScene(p, 0);
  EXPECT_GE(scene->num_objects(), 2);
  for (int i = 0; i < scene->num_objects(); ++i) {
    EXPECT_GT(scene->ObjectCom(i).z(), scene->platform_top_z()) << scene->object_name(i);
    EXPECT_LT(scene->ObjectCom(i).z(), scene->platform_top_z() + 0.2) << scene->object_name(i);
  }
}

TEST_F(Clutter, OracleClearsTheTable) {
  const ClutterParams p = Small(2);
  const ClutterResult r = RunClutter(p, {"oracle"}, {{"oracle", MakeOracleClutterPlanner()}});
  ASSERT_EQ(r.rounds.size(), 1u);
  EXPECT_EQ(r.rounds[0].stop, ClutterStop::kCleared);
  EXPECT_EQ(r.rounds[0].removed, 2);
  const ClutterSummary s = r.Summarize("oracle");
  EXPECT_EQ(s.percent_cleared(), 100.0);
  EXPECT_EQ(s.grasps, 2);
  const nlohmann::json j = ClutterJson(p, r);
  for (const char* key : {"grasps", "success_rate", "percent_cleared", "ms_per_grasp"})
    EXPECT_TRUE(j["variants"]["oracle"].contains(key)) << key;
  EXPECT_EQ(j["scenes"], "packed");
  EXPECT_EQ(j["objects_per_scene"], 2);
}

TEST_F(Clutter, TwoFailuresInARowEndTheRound) {
  ClutterParams p = Small(1);
  p.max_steps = 5;
  const ClutterResult r = RunClutter(p, {"corner"}, {{"corner", EmptyCornerPlanner()}});
  ASSERT_EQ(r.rounds.size(), 1u);
  EXPECT_EQ(r.rounds[0].stop, ClutterStop::kFailures);
  EXPECT_EQ(r.rounds[0].grasps, 2);
  EXPECT_EQ(r.rounds[0].successes, 0);
  EXPECT_TRUE(r.rounds[0].steps[0].lifted.empty());
}

TEST_F(Clutter, TheStepLimitEndsTheRound) {
  ClutterParams p = Small(1);
  p.max_steps = 1;
  const ClutterResult r = RunClutter(p, {"corner"}, {{"corner", EmptyCornerPlanner()}});
  EXPECT_EQ(r.rounds[0].stop, ClutterStop::kStepLimit);
  EXPECT_EQ(r.rounds[0].steps.size(), 1u);
}

TEST_F(Clutter, NoGraspEndsTheRound) {
  const ClutterParams p = Small(1);
  const ClutterPlanner none = [](const Scene&, const RenderedFrame&) -> ClutterProposal {
    throw DataError("nothing seen");
  };
  const ClutterResult r = RunClutter(p, {"blind"}, {{"blind", none}});
  EXPECT_EQ(r.rounds[0].stop, ClutterStop::kNoGrasp);
  EXPECT_EQ(r.rounds[0].grasps, 0);
  EXPECT_EQ(r.rounds[0].steps.at(0).message, "nothing seen");
}

TEST_F(Clutter, AStepReportsWhatCameUp) {
  const ClutterParams p = Small(2);
  auto scene = BuildClutterScene(p, 0);
  const ClutterStepResult s = ClutterStep(*scene, MakeOracleClutterPlanner(), p.trial);
  ASSERT_TRUE(s.executed);
  EXPECT_EQ(s.frame.width, scene->camera().width);
  ASSERT_EQ(s.lifted.size(), 1u);
  EXPECT_EQ(s.lifted[0], s.target);
  EXPECT_FALSE(s.trial.log.empty());
}

// The frame's depth with a block `height_m` above the table under the +x jaw of `g` (a neighbour
// where there is none), as the jaw check reads it.
void PaintNeighbourUnderPlusJaw(const Scene& scene, RenderedFrame& frame, const Grasp& g, const GraspTrialParams& trial) {
  const JawClearance before = CheckClutterJaws(scene, frame, g, trial);
  const double z = before.centre_depth_m;
  const CameraIntrinsics& K = scene.camera();
  const double c = std::cos(g.theta), s = std::sin(g.theta);
  const double reach = before.open_m / 2 + scene.finger_thickness_m() / 2;
  const double u0 = g.x + K.fx * reach * c / z, v0 = g.y - K.fy * reach * s / z;
  const int r = static_cast<int>(std::ceil(K.fx * 0.003 / z));  // a 6 mm post: the shifted grasps miss it
  for (int v = static_cast<int>(v0) - r; v <= static_cast<int>(v0) + r; ++v) {
    for (int u = static_cast<int>(u0) - r; u <= static_cast<int>(u0) + r; ++u) {
      if (u >= 0 && v >= 0 && u < frame.width && v < frame.height) {
        frame.depth_m[static_cast<size_t>(v) * frame.width + u] = static_cast<float>(z);
      }
    }
  }
}

TEST_F(Clutter, TheOraclesAlternativesFollowItsGraspAndChangeNothingFirst) {
  const ClutterParams p = Small(2);
  auto scene = BuildClutterScene(p, 0);
  const RenderedFrame frame = Renderer(*scene).Render(*scene);
  const ClutterProposal plain = MakeOracleClutterPlanner()(*scene, frame);
  const ClutterProposal alt = MakeOracleClutterPlanner(true)(*scene, frame);
  ASSERT_EQ(plain.ranked.size(), 2u);
  ASSERT_GE(alt.ranked.size(), 4u);
  EXPECT_EQ(alt.ranked[0].object, plain.ranked[0].object);
  EXPECT_EQ(alt.ranked[0].grasp.x, plain.ranked[0].grasp.x);
  EXPECT_EQ(alt.ranked[0].grasp.theta, plain.ranked[0].grasp.theta);
  // Next: the same object, closing along its long axis.
  EXPECT_EQ(alt.ranked[1].object, plain.ranked[0].object);
  const double turn = std::abs(std::remainder(alt.ranked[1].grasp.theta - plain.ranked[0].grasp.theta, kPi));
  EXPECT_NEAR(turn, kPi / 2, 0.05);
}

TEST_F(Clutter, TheJawCheckSkipsACandidateThatClosesOnAir) {
  const ClutterParams p = Small(2);
  auto scene = BuildClutterScene(p, 0);
  const RenderedFrame frame = Renderer(*scene).Render(*scene);
  ClutterProposal mixed = EmptyCornerPlanner()(*scene, frame);
  const ClutterProposal oracle = MakeOracleClutterPlanner()(*scene, frame);
  mixed.ranked.insert(mixed.ranked.end(), oracle.ranked.begin(), oracle.ranked.end());
  // The oracle's grasps on a packed table have room.
  EXPECT_TRUE(CheckClutterJaws(*scene, frame, oracle.ranked[0].grasp, p.trial))
      << CheckClutterJaws(*scene, frame, oracle.ranked[0].grasp, p.trial).reason;
  const ClutterProposal checked = CheckProposalJaws(mixed, *scene, frame, p.trial);
  ASSERT_EQ(checked.ranked.size(), 3u);
  EXPECT_EQ(checked.ranked[0].object, oracle.ranked[0].object);
  EXPECT_EQ(checked.ranked[1].object, -1);  // the skipped one keeps its place behind
  EXPECT_EQ(checked.jaw_note.rfind("jaw check skipped 1: background (nothing between the jaws", 0), 0u)
      << checked.jaw_note;
  // Nothing skipped: no note, the order kept.
  const ClutterProposal clean = CheckProposalJaws(oracle, *scene, frame, p.trial);
  EXPECT_TRUE(clean.jaw_note.empty()) << clean.jaw_note;
  EXPECT_EQ(clean.ranked[0].grasp.x, oracle.ranked[0].grasp.x);
}

TEST_F(Clutter, TheJawCheckTurnsTheOraclesGraspAwayFromANeighbour) {
  const ClutterParams p = Small(2);
  auto scene = BuildClutterScene(p, 0);
  RenderedFrame frame = Renderer(*scene).Render(*scene);
  const ClutterProposal alt = MakeOracleClutterPlanner(true)(*scene, frame);
  ASSERT_GE(alt.ranked.size(), 2u);
  PaintNeighbourUnderPlusJaw(*scene, frame, alt.ranked[0].grasp, p.trial);
  const JawClearance blocked = CheckClutterJaws(*scene, frame, alt.ranked[0].grasp, p.trial);
  EXPECT_EQ(blocked.jaw[1], JawFootprint::kBlocked) << blocked.reason;
  const ClutterProposal checked = CheckProposalJaws(alt, *scene, frame, p.trial);
  // The same object still comes first, by another of its grasps (here: shifted along its axis,
  // off the post).
  EXPECT_EQ(checked.ranked[0].object, alt.ranked[0].object) << checked.jaw_note;
  const Grasp& chosen = checked.ranked[0].grasp;
  const Grasp& first = alt.ranked[0].grasp;
  EXPECT_TRUE(chosen.x != first.x || chosen.y != first.y || chosen.theta != first.theta);
  EXPECT_TRUE(CheckClutterJaws(*scene, frame, chosen, p.trial));
  EXPECT_NE(checked.jaw_note.find("(the +x jaw lands on something"), std::string::npos) << checked.jaw_note;
}

TEST_F(Clutter, WithTheJawCheckTheStepRecordSaysWhatItDid) {
  ClutterParams p = Small(1);
  p.max_steps = 1;
  p.jaw_check = true;
  const ClutterResult r = RunClutter(p, {"corner"}, {{"corner", EmptyCornerPlanner()}});
  ASSERT_EQ(r.rounds.at(0).steps.size(), 1u);
  // Its only grasp fails the check and is executed anyway.
  EXPECT_EQ(r.rounds[0].steps[0].message.rfind("jaw check: none of 1 candidates clear, executing the best: background (", 0), 0u)
      << r.rounds[0].steps[0].message;
  EXPECT_EQ(ClutterJson(p, r).value("jaw_check", false), true);
  p.jaw_check = false;
  EXPECT_FALSE(ClutterJson(p, r).contains("jaw_check"));
}

TEST(OracleGrasp, ANonFiniteTurnOrShiftIsNamed) {
  const auto scene = BuildClutterScene(Small(1), 0);
  OracleParams op;
  op.centre_shift_m = std::nan("");
  EXPECT_EQ(ErrorOf<std::invalid_argument>([&] { OracleGrasp(*scene, 0, op); }),
            "oracle closing rotation and centre shift must be finite, got 0 and nan");
}

TEST_F(Clutter, TheSceneGivesTheJawCheckItsFingers) {
  const Scene scene(Small(1).scene);
  EXPECT_EQ(scene.jaw_width_m(), scene.params().gripper.jaw_m);
  EXPECT_NEAR(scene.finger_thickness_m(), 0.014, 1e-12);
  const JawClearanceParams jp = JawClearanceParamsFor(scene, GraspTrialParams{}, scene.camera().cx, scene.camera().cy);
  EXPECT_EQ(jp.max_opening_m, scene.max_opening_m());
  EXPECT_EQ(jp.tcp_to_fingertip_m, scene.tcp_to_fingertip_m());
  // The floor: 3 mm above the platform top, seen along the central ray.
  const Eigen::Vector3d p_B = scene.X_BC() * (jp.max_fingertip_depth_m * Eigen::Vector3d(0, 0, 1));
  EXPECT_NEAR(p_B.z(), scene.platform_top_z() + 0.003, 1e-9);
}

}  // namespace
}  // namespace graspkit::sim
