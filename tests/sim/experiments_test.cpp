#include <gtest/gtest.h>

#include <cmath>

#include "graspkit/core/angles.h"
#include "graspkit/core/error.h"
#include "graspkit/sim/renderer.h"
#include "graspkit/sim/torque_experiment.h"
#include "graspkit/sim/trials.h"

namespace graspkit::sim {
namespace {

// The target: peak |Mz| at 0° at least 3× lower than at 10° for the paper's objects.
TEST(TorqueExperiment, AngleErrorRaisesThePeakZTorqueOfEveryPaperObject) {
  for (const std::string& name : PaperObjectNames()) {
    TorqueExperimentParams p;
    p.object = name;
    p.angle_errors_deg = {0.0, 10.0};
    const TorqueExperimentResult r = RunTorqueExperiment(p);
    ASSERT_EQ(r.runs.size(), 2u);
    for (const TorqueRun& run : r.runs) EXPECT_EQ(run.outcome, TrialOutcome::kSuccess) << name;
    EXPECT_GT(r.runs[1].peak_abs_mz_nm, 3.0 * r.runs[0].peak_abs_mz_nm) << name;
    EXPECT_GT(r.runs[1].mean_abs_mz_nm, 3.0 * r.runs[0].mean_abs_mz_nm) << name;
    EXPECT_GT(r.runs[1].peak_abs_mz_nm, 0.2) << name;
  }
}

TEST(TorqueExperiment, BadParametersThrow) {
  TorqueExperimentParams p;
  p.object = "spoon";
  EXPECT_THROW(RunTorqueExperiment(p), std::invalid_argument);
  p.object = "banana";
  p.angle_errors_deg = {};
  EXPECT_THROW(RunTorqueExperiment(p), std::invalid_argument);
  p.angle_errors_deg = {0.0};
  p.x_m = 0.4;  // off the platform
  EXPECT_THROW(RunTorqueExperiment(p), std::invalid_argument);
}

// A grasp out of the arm's reach is an outcome of the run, not an argument error: the platform
// is stretched to 1.2 m and the object (with the camera over it) placed at its far end.
TEST(TorqueExperiment, UnreachableGraspIsRecordedInTheRun) {
  TorqueExperimentParams p;
  p.object = "screwdriver";
  p.angle_errors_deg = {0.0, 10.0};
  p.scene.platform.p_BP = Eigen::Vector3d(0.6, 0.0, 0.10);
  p.scene.platform.half_size_m = Eigen::Vector2d(0.6, 0.2);
  p.scene.camera_offset_m = Eigen::Vector2d(0.5, 0.0);
  p.x_m = 0.5;
  const TorqueExperimentResult r = RunTorqueExperiment(p);
  ASSERT_EQ(r.runs.size(), 2u);
  for (const TorqueRun& run : r.runs) {
    EXPECT_EQ(run.outcome, TrialOutcome::kUnreachable);
    EXPECT_NE(run.message.find("no IK solution for the pre-grasp pose at (1.1"), std::string::npos)
        << run.message;
    EXPECT_TRUE(run.log.empty());
    EXPECT_EQ(run.peak_abs_mz_nm, 0.0);
  }
}

TEST(Trials, PlacementsAreSeededAndIndependentOfTheObjectList) {
  const Placement a = RandomPlacement(1, "mouse", 3, 0.08);
  const Placement b = RandomPlacement(1, "mouse", 3, 0.08);
  EXPECT_EQ(a.x_m, b.x_m);
  EXPECT_EQ(a.yaw_rad, b.yaw_rad);
  EXPECT_NE(RandomPlacement(2, "mouse", 3, 0.08).x_m, a.x_m);
  EXPECT_NE(RandomPlacement(1, "pliers", 3, 0.08).x_m, a.x_m);
  for (int k = 0; k < 50; ++k) {
    const Placement p = RandomPlacement(7, "glue_stick", k, 0.08);
    EXPECT_LE(std::abs(p.x_m), 0.08);
    EXPECT_LE(std::abs(p.y_m), 0.08);
    EXPECT_LE(std::abs(p.yaw_rad), 3.1416);
  }
}

// --clutter: two objects a scene, grasped in turn, the first removed before the second.
TEST(Trials, ClutterGraspsEachObjectOfTheSceneInTurn) {
  TrialsParams p;
  p.objects = {"mouse", "glue_stick"};
  p.placements = 1;
  p.clutter = 2;
  auto source = MakeOracleGraspSource();
  const TrialsResult r = RunGraspTrials(p, *source);
  ASSERT_EQ(r.trials.size(), 4u);  // 2 objects under test × 1 placement × 2 objects a scene
  EXPECT_EQ(r.trials[0].object, "mouse");
  EXPECT_EQ(r.trials[1].object, "glue_stick");
  EXPECT_EQ(r.trials[2].object, "glue_stick");
  EXPECT_EQ(r.trials[3].object, "mouse");
  EXPECT_EQ(r.Total("oracle").success, 4);
  EXPECT_EQ(r.scenes_built, 4);
  p.clutter = 7;
  EXPECT_THROW(p.Validate(), std::invalid_argument);
}

TEST(Trials, OracleGraspsLiftTheObjectsAndRepeatExactly) {
  TrialsParams p;
  p.objects = {"mouse", "glue_stick"};
  p.placements = 2;
  auto source = MakeOracleGraspSource();
  const TrialsResult a = RunGraspTrials(p, *source);
  ASSERT_EQ(a.trials.size(), 4u);
  EXPECT_EQ(a.Total("oracle").trials, 4);
  EXPECT_EQ(a.Total("oracle").success, 4);
  EXPECT_EQ(a.PerObject("oracle").at("mouse").success, 2);
  EXPECT_GT(a.sim_time_s, 20.0);
  EXPECT_EQ(a.scenes_built, 4);
  EXPECT_GT(a.scene_build_wall_s, 0.0);
  EXPECT_EQ(a.physics_steps, std::lround(a.sim_time_s / p.scene.timestep_s));
  const TrialsResult b = RunGraspTrials(p, *source);
  for (size_t i = 0; i < a.trials.size(); ++i) {
    EXPECT_EQ(a.trials[i].lift_m, b.trials[i].lift_m);  // bit for bit
    EXPECT_EQ(a.trials[i].peak_abs_mz_nm, b.trials[i].peak_abs_mz_nm);
  }
  p.objects = {"spoon"};
  EXPECT_THROW(RunGraspTrials(p, *source), std::invalid_argument);
}

// The detector seam with a stand-in detector: a decoy off the object scores higher than the
// oracle's grasp on it; the source must pick the one centred on the object's mask, and the
// trials must run both variants over the same placements.
TEST(Trials, DetectorSourcePicksTheBestGraspOnTheObjectMask) {
  const Scene* current = nullptr;
  DetectorSourceParams dp;
  dp.model = "stand-in";
  dp.has_stage2 = true;
  dp.detect = [&current](const RenderedFrame& frame) {
    EXPECT_EQ(frame.width, 640);
    Grasp on = OracleGrasp(*current, 0).grasp;
    on.score = 0.6;
    Grasp decoy{40, 40, 30, 15, 0.3, 0.9};
    DetectorOutput out;
    out.stage1 = {decoy, on};
    Grasp fused = on;
    fused.theta += 0.01;
    out.fused = std::vector<Grasp>{fused};
    return out;
  };
  auto source = MakeDetectorGraspSource(dp);
  EXPECT_EQ(source->variants(), (std::vector<std::string>{"stage1", "fused", "refined"}));
  SceneParams sp;
  ObjectPlacement o;
  o.model = BuiltinObject("shampoo");
  sp.objects = {o};
  Scene scene(sp);
  current = &scene;
  RenderedFrame frame;
  try {
    Renderer renderer(scene);
    frame = renderer.Render(scene);
  } catch (const DataError& e) {
    GTEST_SKIP() << "no headless rendering here: " << e.what();
  }
  GraspQuery q;
  q.scene = &scene;
  q.frame = &frame;
  const std::vector<GraspCandidate> c = source->Propose(q);
  ASSERT_EQ(c.size(), 3u);
  EXPECT_EQ(c[0].variant, "stage1");
  EXPECT_DOUBLE_EQ(c[0].grasp.score, 0.6);
  EXPECT_FALSE(c[0].depth_m.has_value());  // the trial reads it from the rendered depth
  EXPECT_EQ(c[1].variant, "fused");
  // The fused grasp refined on the rendered mask: the same pick, its centre moved onto the
  // shampoo's chord (the oracle's centre is the chord's middle already), its angle the mask's.
  EXPECT_EQ(c[2].variant, "refined");
  EXPECT_TRUE(c[2].failure.empty()) << c[2].failure;
  EXPECT_NEAR(c[2].grasp.x, c[1].grasp.x, 3.0);
  EXPECT_NEAR(c[2].grasp.y, c[1].grasp.y, 3.0);
  EXPECT_DOUBLE_EQ(c[2].grasp.score, c[1].grasp.score);
  EXPECT_FALSE(BestGraspOnObject({Grasp{40, 40, 30, 15, 0.3, 0.9}}, frame, 0).has_value());
}

TEST(Trials, DetectorVariantsRunOverTheOraclesPlacements) {
  // A stand-in detector that forwards the oracle: each scene is the one being queried.
  TrialsParams p;
  p.objects = {"glasses_case"};
  p.placements = 1;
  struct Forward final : GraspSource {
    std::string name() const override { return "detector"; }
    std::vector<std::string> variants() const override { return {"stage1", "fused"}; }
    bool needs_image() const override { return true; }
    std::vector<GraspCandidate> Propose(const GraspQuery& q) override {
      EXPECT_NE(q.frame, nullptr);
      GraspCandidate c = OracleGrasp(*q.scene, q.object);
      c.depth_m.reset();  // from the rendered depth, as a detector's would be
      GraspCandidate d = c;
      c.variant = "stage1";
      d.variant = "fused";
      return {c, d};
    }
  } forward;
  TrialsResult r;
  try {
    r = RunGraspTrials(p, forward);
  } catch (const DataError& e) {
    GTEST_SKIP() << "no headless rendering here: " << e.what();
  }
  ASSERT_EQ(r.trials.size(), 2u);
  EXPECT_EQ(r.Total("stage1").success, 1) << r.trials[0].message;
  EXPECT_EQ(r.Total("fused").success, 1) << r.trials[1].message;
  const TrialsResult oracle = RunGraspTrials(p, *MakeOracleGraspSource());
  EXPECT_EQ(oracle.trials[0].x_m, r.trials[0].x_m);
  EXPECT_EQ(oracle.trials[0].yaw_rad, r.trials[1].yaw_rad);
}

// With the oracle beside it, a detector that finds nothing on the object loses its own trial only:
// the oracle's still runs, and the summary compares the angles where both grasped.
TEST(Trials, DetectorBesideTheOracleFailsAloneAndIsComparedByAngle) {
  TrialsParams p;
  p.objects = {"glasses_case"};
  p.placements = 3;
  DetectorSourceParams dp;
  dp.model = "stand-in";
  dp.with_oracle = true;
  int calls = 0;
  // Placement 0: a grasp off the object only; 1: the detection throws; 2: a grasp at the mask's
  // centroid along the image x axis.
  dp.detect = [&calls](const RenderedFrame& frame) {
    DetectorOutput out;
    const int call = calls++;
    if (call == 0) out.stage1 = {Grasp{40, 40, 30, 15, 0.3, 0.9}};
    if (call == 1) throw DataError("stand-in detector failed");
    if (call == 2) {
      double su = 0, sv = 0, n = 0;
      for (int v = 0; v < frame.height; ++v) {
        for (int u = 0; u < frame.width; ++u) {
          if (frame.segmentation[static_cast<size_t>(v) * frame.width + u] != 1) continue;
          su += u;
          sv += v;
          ++n;
        }
      }
      out.stage1 = {Grasp{su / n, sv / n, 60, 20, 0.0, 0.8}};
    }
    return out;
  };
  auto source = MakeDetectorGraspSource(dp);
  EXPECT_EQ(source->variants(), (std::vector<std::string>{"oracle", "stage1"}));
  TrialsResult r;
  try {
    r = RunGraspTrials(p, *source);
  } catch (const DataError& e) {
    GTEST_SKIP() << "no headless rendering here: " << e.what();
  }
  ASSERT_EQ(r.trials.size(), 6u);
  EXPECT_EQ(r.Total("oracle").success, 3) << r.trials[0].message << " / " << r.trials[2].message;
  EXPECT_EQ(r.trials[1].outcome, TrialOutcome::kMissed);
  EXPECT_FALSE(r.trials[1].has_grasp);
  EXPECT_NE(r.trials[1].message.find("found no grasp centred on 'glasses_case'"), std::string::npos)
      << r.trials[1].message;
  EXPECT_EQ(r.trials[3].outcome, TrialOutcome::kMissed);
  EXPECT_EQ(r.trials[3].message, "stand-in detector failed");
  EXPECT_TRUE(r.trials[5].has_grasp);
  const VariantSummary o = r.Summarize("oracle");
  EXPECT_EQ(o.torque_trials, 3);
  EXPECT_EQ(o.angle_trials, 0);
  const VariantSummary d = r.Summarize("stage1");
  EXPECT_EQ(d.tally.trials, 3);
  EXPECT_EQ(d.angle_trials, 1);
  EXPECT_NEAR(d.median_angle_to_oracle_deg,
              RadToDeg(GraspAngleDistance(r.trials[5].grasp.theta, r.trials[4].grasp.theta)), 1e-9);
  EXPECT_GT(d.median_angle_to_oracle_deg, 0.0);
}

TEST(GraspSource, PickPrefersGraspsNearTheObjectsCentroid) {
  // A 100×20 px object (label 1) on a 200×100 frame, centroid (99.5, 49.5).
  RenderedFrame f;
  f.width = 200;
  f.height = 100;
  f.segmentation.assign(200 * 100, 0);
  for (int v = 40; v < 60; ++v) {
    for (int u = 50; u < 150; ++u) f.segmentation[v * 200 + u] = 1;
  }
  const Grasp end{140, 50, 30, 15, 0.0, 0.9};      // best, at the object's end
  const Grasp middle{105, 50, 30, 15, 0.0, 0.5};   // above half the best, near the centre
  const Grasp centre{100, 50, 30, 15, 0.0, 0.2};   // at the centre, but below half the best
  const Grasp off{100, 10, 30, 15, 0.0, 0.95};     // off the object
  const std::vector<Grasp> ranked{off, end, middle, centre};
  EXPECT_EQ(PickGraspOnObject(ranked, f, 0, GraspPick::kBestScore)->x, 140);
  EXPECT_EQ(PickGraspOnObject(ranked, f, 0, GraspPick::kNearCentroid)->x, 105);
  EXPECT_EQ(PickGraspOnObject(ranked, f, 0, GraspPick::kNearCentroid, 0.1)->x, 100);
  EXPECT_FALSE(PickGraspOnObject({off}, f, 0, GraspPick::kNearCentroid).has_value());
  EXPECT_THROW(PickGraspOnObject(ranked, f, 0, GraspPick::kNearCentroid, 0.0), std::invalid_argument);
  EXPECT_EQ(ParseGraspPick("centroid"), GraspPick::kNearCentroid);
  EXPECT_EQ(ToString(ParseGraspPick("score")), "score");
  EXPECT_THROW(ParseGraspPick("nearest"), std::invalid_argument);
}

TEST(Trials, SummaryMeasuresTheAngleToTheOraclesGrasp) {
  TrialsResult r;
  r.variants = {"oracle", "stage1"};
  auto record = [](const char* variant, int placement, double theta_deg, TrialOutcome outcome, double peak) {
    TrialRecord t;
    t.object = "mouse";
    t.placement = placement;
    t.variant = variant;
    t.has_grasp = true;
    t.grasp = Grasp{320, 240, 40, 20, DegToRad(theta_deg), 1.0};
    t.outcome = outcome;
    t.peak_abs_mz_nm = peak;
    return t;
  };
  r.trials = {record("oracle", 0, 89.0, TrialOutcome::kSuccess, 0.001),
              record("stage1", 0, -85.0, TrialOutcome::kSuccess, 0.1),  // 6° across the ±90° seam
              record("oracle", 1, 10.0, TrialOutcome::kSuccess, 0.003),
              record("stage1", 1, 30.0, TrialOutcome::kMissed, 0.0)};
  const VariantSummary s = r.Summarize("stage1");
  EXPECT_EQ(s.tally.trials, 2);
  EXPECT_EQ(s.tally.success, 1);
  EXPECT_EQ(s.torque_trials, 1);
  EXPECT_DOUBLE_EQ(s.median_peak_abs_mz_nm, 0.1);
  EXPECT_EQ(s.angle_trials, 2);
  EXPECT_NEAR(s.median_angle_to_oracle_deg, 13.0, 1e-9);
  EXPECT_NEAR(s.mean_angle_to_oracle_deg, 13.0, 1e-9);
  EXPECT_NEAR(r.Summarize("oracle").median_peak_abs_mz_nm, 0.002, 1e-12);
}

}  // namespace
}  // namespace graspkit::sim
