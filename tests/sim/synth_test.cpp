#include "graspkit/synth/synth.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <string>

#include "error_of.h"
#include "graspkit/config/json_config.h"
#include "graspkit/core/angles.h"
#include "graspkit/core/camera.h"
#include "graspkit/core/error.h"
#include "graspkit/core/file_io.h"
#include "graspkit/core/grasp_pose.h"
#include "graspkit/core/rectangle_metric.h"
#include "graspkit/core/rotation.h"
#include "graspkit/data/cornell.h"
#include "graspkit/sim/renderer.h"
#include "test_util.h"
#include "sim/egl.h"

namespace graspkit::sim {
namespace {

namespace fs = std::filesystem;
using test::ErrorOf;

nlohmann::json ReadJson(const std::string& path) { return ParseJson(ReadFileToString(path), path); }

// Two scenes of up to three objects, two candidates an object: 8 simulated grasps (seed 6 gives
// 4 objects, 5 positives and 3 negatives).
SynthParams SmallSet() {
  SynthParams p;
  p.scenes = 2;
  p.seed = 6;
  p.max_objects = 3;
  p.max_candidates = 2;
  return p;
}

std::string Bytes(const fs::path& p) { return ReadFileToString(p); }

// The small set, generated on first use in this process with one job (and, for the test that
// compares them, with two), shared by the tests below.
class SynthSet : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!HaveEgl()) GTEST_SKIP() << "no headless EGL/OpenGL here";
  }
  struct Generated {
    test::TempDir dir;
    SynthSummary summary;
  };
  static const Generated& Set(int jobs) {
    static std::map<int, std::unique_ptr<Generated>> sets;
    std::unique_ptr<Generated>& g = sets[jobs];
    if (!g) {
      g = std::make_unique<Generated>();
      SynthParams p = SmallSet();
      p.jobs = jobs;
      g->summary = RunSynth(p, g->dir.path() / "set");
    }
    return *g;
  }
  static fs::path Dir(int jobs = 1) { return Set(jobs).dir.path() / "set"; }
};

TEST_F(SynthSet, CornellReadsTheFolder) {
  const std::vector<CornellSample> samples = ScanCornell(Dir());
  ASSERT_EQ(samples.size(), 2u);
  EXPECT_EQ(samples[0].name, "pcd2000");
  EXPECT_EQ(samples[1].id, 2001);
  int positives = 0, negatives = 0;
  for (const CornellSample& s : samples) {
    EXPECT_FALSE(s.depth.empty());
    EXPECT_FALSE(s.negative.empty());
    const CornellLabels labels = LoadLabels(s);
    positives += static_cast<int>(labels.positive.size());
    negatives += static_cast<int>(labels.negative.size());
    const cv::Mat rgb = ReadRgb(s);
    const cv::Mat depth = ReadDepth(s, rgb.size());
    EXPECT_EQ(rgb.size(), cv::Size(640, 480));
    // Metres: the platform is about 0.7 m from the camera.
    EXPECT_NEAR(depth.at<float>(240, 320), 0.70, 0.08);
  }
  EXPECT_EQ(positives, Set(1).summary.positive);
  EXPECT_EQ(negatives, Set(1).summary.negative);
  EXPECT_GT(Set(1).summary.positive, 0);
  EXPECT_GT(Set(1).summary.negative, 0);
  EXPECT_EQ(Set(1).summary.scenes, 2);
}

// Each positive label, as a prediction, against the labels read back: correct at every threshold.
TEST_F(SynthSet, LabelsScoreOneAgainstThemselves) {
  RectangleMetricAccumulator acc;
  for (const CornellSample& s : ScanCornell(Dir())) {
    const CornellLabels labels = LoadLabels(s);
    for (const Grasp& g : labels.positive) acc.Add(&g, labels.positive);
  }
  ASSERT_EQ(acc.images(), Set(1).summary.positive);
  for (double j : kReportedJaccardThresholds) EXPECT_EQ(acc.Accuracy(j), 1.0) << "J = " << j;
}

// What "verified" means: every positive label, read back from the folder with the depth and
// calibration written beside it, lifts its object when executed again in the scene.
TEST_F(SynthSet, EveryPositiveLabelLiftsAgain) {
  const SynthParams p = SmallSet();
  int executed = 0;
  for (const CornellSample& s : ScanCornell(Dir())) {
    const std::string stem = (Dir() / s.name).string();
    const CameraIntrinsics K = IntrinsicsFromJson(ReadJson(stem + "camera.json"));
    const Eigen::Isometry3d X_BC = HandEyeFromJson(ReadJson(stem + "X_BC.json"));
    const cv::Mat depth = ReadDepth(s);
    const cv::Mat mask = cv::imread(stem + "mask.png", cv::IMREAD_UNCHANGED);
    const DepthImageView view{depth.ptr<float>(), depth.cols, depth.rows, 0};
    for (const Grasp& g : LoadLabels(s).positive) {
      const int label =
          mask.at<std::uint8_t>(static_cast<int>(std::lround(g.y)), static_cast<int>(std::lround(g.x)));
      ASSERT_GT(label, 0) << s.name << ": a label off every object: " << ToString(g);
      Scene scene(SynthSceneParams(p, s.id - p.first_id));
      scene.Settle(p.settle_s);
      const GraspTrialResult r = RunGraspTrial(scene, label - 1, GraspToBase(g, view, K, X_BC), p.trial);
      EXPECT_EQ(r.outcome, TrialOutcome::kSuccess) << s.name << " " << ToString(g) << ": " << r.message;
      ++executed;
    }
  }
  EXPECT_EQ(executed, Set(1).summary.positive);
}

TEST_F(SynthSet, SameSeedSameBytesWhateverTheJobs) {
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(Dir())) names.insert(e.path().filename().string());
  EXPECT_EQ(names.size(), 16u);  // 8 files a scene
  for (const std::string& n : names) {
    ASSERT_TRUE(fs::exists(Dir(2) / n)) << n;
    EXPECT_EQ(Bytes(Dir() / n), Bytes(Dir(2) / n)) << n;
  }
}

TEST_F(SynthSet, MasksBoxesAndCalibrationAreThoseOfTheScene) {
  const SynthParams p = SmallSet();
  for (const CornellSample& s : ScanCornell(Dir())) {
    const std::string stem = (Dir() / s.name).string();
    const cv::Mat mask = cv::imread(stem + "mask.png", cv::IMREAD_UNCHANGED);
    ASSERT_EQ(mask.type(), CV_8UC1);
    const nlohmann::json boxes = ReadJson(stem + "boxes.json");
    const SceneParams cell = SynthSceneParams(p, s.id - p.first_id);
    ASSERT_EQ(boxes.at("objects").size(), cell.objects.size());
    ASSERT_GE(cell.objects.size(), 1u);
    ASSERT_LE(cell.objects.size(), 3u);
    Scene scene(cell);
    scene.Settle(p.settle_s);
    // The calibration written is the camera the scene was rendered with.
    const CameraIntrinsics K = IntrinsicsFromJson(ReadJson(stem + "camera.json"));
    const Eigen::Isometry3d X_BC = HandEyeFromJson(ReadJson(stem + "X_BC.json"));
    EXPECT_TRUE(X_BC.isApprox(scene.X_BC(), 1e-12));
    const double tilt_deg =
        RadToDeg(RotationDistance(X_BC.linear(), Eigen::Vector3d(1, -1, -1).asDiagonal().toDenseMatrix()));
    EXPECT_GT(tilt_deg, 0.01);                                       // the camera pose varies ...
    EXPECT_LT(tilt_deg, std::sqrt(3.0) * p.camera_tilt_deg + 1e-9);  // ... a little
    double max_label = 0;
    cv::minMaxLoc(mask, nullptr, &max_label);
    EXPECT_EQ(max_label, static_cast<double>(cell.objects.size()));  // no robot label (255)
    for (size_t k = 0; k < cell.objects.size(); ++k) {
      const nlohmann::json& o = boxes["objects"][k];
      EXPECT_EQ(o.at("label").get<int>(), static_cast<int>(k) + 1);
      EXPECT_EQ(cell.objects[k].model.name.rfind(o.at("name").get<std::string>(), 0), 0u);
      const int area = cv::countNonZero(mask == static_cast<int>(k) + 1);
      EXPECT_EQ(o.at("area_px").get<int>(), area);
      // The object's centre of mass, projected with the written calibration, lies in its box
      // and (nearly always) on its mask.
      const Eigen::Vector2d px = Project(K, X_BC.inverse() * scene.ObjectCom(static_cast<int>(k)));
      const nlohmann::json& b = o.at("box");
      const double th = DegToRad(b.at("theta_deg").get<double>());
      const Eigen::Vector2d d = px - Eigen::Vector2d(b.at("x").get<double>(), b.at("y").get<double>());
      const double along = d.x() * std::cos(th) - d.y() * std::sin(th);
      const double across = d.x() * std::sin(th) + d.y() * std::cos(th);
      EXPECT_LE(std::abs(along), b.at("w").get<double>() / 2 + 1) << s.name << " object " << k;
      EXPECT_LE(std::abs(across), b.at("h").get<double>() / 2 + 1) << s.name << " object " << k;
      EXPECT_GE(b.at("w").get<double>(), b.at("h").get<double>());
    }
  }
}

TEST(SynthScenes, SeedsAndIndicesDrawDifferentScenes) {
  SynthParams p = SmallSet();
  p.scenes = 5;
  std::set<std::string> xmls;
  for (int i = 0; i < p.scenes; ++i) {
    const std::string xml = BuildSceneXml(SynthSceneParams(p, i));
    EXPECT_EQ(xml, BuildSceneXml(SynthSceneParams(p, i)));  // reproducible
    xmls.insert(xml);
  }
  p.seed = 8;
  xmls.insert(BuildSceneXml(SynthSceneParams(p, 0)));
  EXPECT_EQ(xmls.size(), 6u);
}

TEST(SynthScenes, ObjectsLieApartOnThePlatform) {
  SynthParams p;
  p.scenes = 30;
  p.max_objects = SynthMaxObjectsThatFit(p);
  ASSERT_GE(p.max_objects, 3);
  for (int i = 0; i < p.scenes; ++i) {
    const SceneParams cell = SynthSceneParams(p, i);
    ASSERT_GE(cell.objects.size(), 1u);
    ASSERT_LE(cell.objects.size(), static_cast<size_t>(p.max_objects));
    std::set<std::string> names;
    for (const ObjectPlacement& o : cell.objects) {
      EXPECT_TRUE(names.insert(o.model.name).second);
      EXPECT_LT(std::abs(o.x_m), p.area_half_m.x());
      EXPECT_LT(std::abs(o.y_m), p.area_half_m.y());
    }
    // Settled, no object rests on another: each lies on the platform.
    Scene scene(cell);
    scene.Settle(0.3);
    for (int k = 0; k < scene.num_objects(); ++k) {
      const double lowest_rise = scene.ObjectPose(k).translation().z() - scene.platform_top_z();
      EXPECT_LT(std::abs(lowest_rise), 0.003) << "scene " << i << ": " << scene.object_name(k);
    }
  }
}

TEST(SynthShards, AreContiguousDisjointAndCoverEveryScene) {
  for (int n : {1, 3, 10, 97}) {
    for (int shards = 1; shards <= std::min(n, 8); ++shards) {
      int next = 0;
      for (int k = 1; k <= shards; ++k) {
        const auto [a, b] = SynthShardRange(n, k, shards);
        EXPECT_EQ(a, next);
        EXPECT_GE(b - a, n / shards);
        EXPECT_LE(b - a, n / shards + 1);
        next = b;
      }
      EXPECT_EQ(next, n);
    }
  }
  EXPECT_EQ(ParseSynthShard("3/8"), std::make_pair(3, 8));
  for (const char* bad : {"", "3", "3/", "/8", "0/8", "9/8", "a/b", "-1/2", "1/2/3"}) {
    EXPECT_THROW(ParseSynthShard(bad), std::invalid_argument) << bad;
  }
  EXPECT_THROW(SynthShardRange(2, 1, 3), std::invalid_argument);
}

TEST(SynthScenes, BadParametersNameTheValue) {
  SynthParams p = SmallSet();
  p.objects = {"banana", "spoon"};
  const std::string unknown = ErrorOf<std::invalid_argument>([&] { p.Validate(); });
  EXPECT_NE(unknown.find("'spoon'"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("glue_stick"), std::string::npos) << unknown;  // the choices

  p = SmallSet();
  p.max_objects = 0;
  EXPECT_NE(ErrorOf<std::invalid_argument>([&] { p.Validate(); }).find("got 0"), std::string::npos);
  p.objects = {"hammer"};
  p.max_objects = 4;
  const std::string crowded = ErrorOf<std::invalid_argument>([&] { p.Validate(); });
  EXPECT_NE(crowded.find("at most 1"), std::string::npos) << crowded;
  EXPECT_EQ(SynthMaxObjectsThatFit(p), 1);

  p = SmallSet();
  p.scenes = 0;
  EXPECT_NE(ErrorOf<std::invalid_argument>([&] { p.Validate(); }).find("got 0"), std::string::npos);
  p.scenes = kSynthLastId - kSynthFirstId + 2;
  EXPECT_NE(ErrorOf<std::invalid_argument>([&] { p.Validate(); }).find("pcd9999"), std::string::npos);
  p = SmallSet();
  EXPECT_NE(ErrorOf<std::invalid_argument>([&] { SynthSceneParams(p, 2); }).find("out of range"),
            std::string::npos);
}

// The high-fidelity cell takes only the objects with a YCB model, each once; checked before
// any asset is read.
TEST(SynthScenes, YcbScenesNameAnObjectWithoutAModel) {
  SynthParams p = SmallSet();
  p.scene.fidelity = SceneFidelity::kHighFidelity;
  p.scene.asset_dir = "/nonexistent/assets/mujoco";
  p.objects = {"banana", "mouse"};
  const std::string msg = ErrorOf<std::invalid_argument>([&] { p.Validate(); });
  EXPECT_NE(msg.find("object 'mouse' has no YCB model"), std::string::npos) << msg;
  EXPECT_NE(msg.find("screwdriver, banana, hammer, wrench"), std::string::npos) << msg;  // those with one
  p.objects = {"banana", "banana"};
  EXPECT_NE(ErrorOf<std::invalid_argument>([&] { p.Validate(); }).find("listed twice"), std::string::npos);
}

// Scenes of the YCB models in the Menagerie UR5e + 2F-85 cell, from ../shared (skipped when
// absent): masks, boxes and lift-verified labels, as for the built-in objects.
TEST(SynthScenes, YcbScenesHaveMasksBoxesAndLiftedLabels) {
  const fs::path assets = GRASPKIT_SHARED_DIR "/assets/mujoco";
  if (!fs::exists(assets / "menagerie") || !fs::exists(assets / "ycb"))
    GTEST_SKIP() << "no MuJoCo assets at " << assets;
  if (!HaveEgl()) GTEST_SKIP() << "no headless EGL/OpenGL here";
  SynthParams p = SmallSet();
  p.seed = 1;
  p.objects = {"banana", "hammer", "screwdriver", "wrench"};
  p.scene.fidelity = SceneFidelity::kHighFidelity;
  p.scene.asset_dir = assets;
  test::TempDir dir;
  const SynthSummary s = RunSynth(p, dir.path() / "set");
  EXPECT_EQ(s.scenes, 2);
  EXPECT_GT(s.positive, 0);
  int positives = 0, negatives = 0;
  const std::vector<CornellSample> samples = ScanCornell(dir.path() / "set");
  ASSERT_EQ(samples.size(), 2u);
  for (const CornellSample& sample : samples) {
    const std::string stem = (dir.path() / "set" / sample.name).string();
    const cv::Mat mask = cv::imread(stem + "mask.png", cv::IMREAD_UNCHANGED);
    ASSERT_FALSE(mask.empty()) << stem;
    const nlohmann::json objects = ReadJson(stem + "boxes.json")["objects"];
    ASSERT_FALSE(objects.empty());
    for (const auto& o : objects) {
      const std::string name = o["name"];
      EXPECT_TRUE(HasHighFidelityModel(name)) << name;
      const int label = o["label"];
      EXPECT_EQ(cv::countNonZero(mask == label), o["area_px"].get<int>()) << name;
      EXPECT_GT(o["area_px"].get<int>(), 500) << name;  // seen whole, not a sliver
      EXPECT_GT(o["box"]["w"].get<double>(), 0) << name;
    }
    const CornellLabels labels = LoadLabels(sample);
    positives += static_cast<int>(labels.positive.size());
    negatives += static_cast<int>(labels.negative.size());
  }
  EXPECT_EQ(positives, s.positive);
  EXPECT_EQ(negatives, s.negative);
}

TEST(SynthScenes, NeverWritesIntoAFolderThatHoldsSomething) {
  test::TempDir dir;
  const fs::path keep = dir.path() / "notes.txt";
  std::ofstream(keep) << "mine";
  const std::string msg = ErrorOf<DataError>([&] { RunSynth(SmallSet(), dir.path()); });
  EXPECT_NE(msg.find("not empty"), std::string::npos) << msg;
  EXPECT_EQ(ReadFileToString(keep), "mine");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 1);
  const std::string file = ErrorOf<DataError>([&] { RunSynth(SmallSet(), keep); });
  EXPECT_NE(file.find("not a folder"), std::string::npos) << file;
}

// The camera's turn (SceneParams::camera_rpy_rad) is rendered as X_BC says: a box top projected
// through X_BC lands on the box, at the depth X_BC gives.
TEST(SceneLooks, TiltedCameraRendersWhatXBCProjects) {
  if (!HaveEgl()) GTEST_SKIP() << "no headless EGL/OpenGL here";
  SceneParams p;
  p.camera_rpy_rad = Eigen::Vector3d(DegToRad(4), DegToRad(-3), DegToRad(10));
  p.camera_offset_m = Eigen::Vector2d(0.02, -0.015);
  ObjectPlacement o;
  o.model = BoxObject("box", {0.03, 0.03, 0.02}, 0.3);
  o.x_m = 0.06;
  o.y_m = -0.04;
  o.fixed = true;
  p.objects.push_back(o);
  Scene scene(p);
  Renderer renderer(scene);
  const RenderedFrame f = renderer.Render(scene);
  for (const Eigen::Vector2d& xy : {Eigen::Vector2d(0.06, -0.04), Eigen::Vector2d(0.08, -0.02)}) {
    const Eigen::Vector3d p_B = p.platform.p_BP + Eigen::Vector3d(xy.x(), xy.y(), 0.04);
    const Eigen::Vector3d p_C = scene.X_BC().inverse() * p_B;
    const Eigen::Vector2d px = Project(scene.camera(), p_C);
    const size_t at = static_cast<size_t>(std::lround(px.y())) * f.width + std::lround(px.x());
    EXPECT_EQ(f.segmentation[at], 1);
    EXPECT_NEAR(f.depth_m[at], p_C.z(), 2e-3);
  }
  // And a platform point away from the box.
  const Eigen::Vector3d p_C = scene.X_BC().inverse() * (p.platform.p_BP + Eigen::Vector3d(-0.12, 0.1, 0));
  const Eigen::Vector2d px = Project(scene.camera(), p_C);
  const size_t at = static_cast<size_t>(std::lround(px.y())) * f.width + std::lround(px.x());
  EXPECT_EQ(f.segmentation[at], 0);
  EXPECT_NEAR(f.depth_m[at], p_C.z(), 1e-3);
}

TEST(SceneLooks, BadLooksNameTheField) {
  SceneParams p;
  p.camera_rpy_rad.y() = 0.7;
  EXPECT_NE(ErrorOf<std::invalid_argument>([&] { p.Validate(); }).find("camera roll, pitch and yaw"),
            std::string::npos);
  p = SceneParams{};
  p.lighting.diffuse = 1.5;
  EXPECT_NE(ErrorOf<std::invalid_argument>([&] { p.Validate(); }).find("light intensities"),
            std::string::npos);
  p = SceneParams{};
  p.platform.rgba[1] = -0.1;
  EXPECT_NE(ErrorOf<std::invalid_argument>([&] { p.Validate(); }).find("platform colour"), std::string::npos);
}

}  // namespace
}  // namespace graspkit::sim
