// graspkit demo: the whole loop on the built-in scene (simulated objects → pipeline → the best
// grasp executed), on the user's own image, and the box demo behind --box. Runs with a tiny model
// the suite trains for itself in a few seconds; skips without the detector or the sim layer.
#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "cli/cli_util.h"
#include "graspkit/core/angles.h"
#include "graspkit/core/rotated_box.h"
#include "test_util.h"

namespace graspkit::test {
namespace {
namespace fs = std::filesystem;

class DemoCli : public ::testing::Test {
 protected:
  void SetUp() override {
    if (RunGraspkit("train --print-config").out.find("\"model\"") == std::string::npos) {
      GTEST_SKIP() << "built without the detector";
    }
    if (RunGraspkit("sim --help").out.find("clutter") == std::string::npos) GTEST_SKIP() << "built without the sim layer";
  }
  // A tiny model with both stage-2 heads, trained a few steps on synthetic scenes (`graspkit
  // synth`: rendered frames, their masks and verified labels), once for the suite; without EGL
  // (no renderer) on Cornell-layout bar images instead.
  static std::string TinyModel() {
    static TempDir dir;
    static std::string model;
    if (model.empty()) {
      const fs::path data = dir.path() / "synth";
      const RunResult s = RunGraspkit("synth --n 2 --seed 1 --max-objects 2 --out " + Quote(data.string()) + " -q");
      if (s.code != 0) {
        fs::create_directories(data);
        for (int id = 100; id < 104; ++id) WriteSample(data, id, true);
      }
      const std::string out = (dir.path() / "tiny.pt").string();
      const RunResult r = RunLab("train --data " + Quote(data.string()) + " -o " + Quote(out) +
                                      " --epochs 2 --seg-channels 8 --center-channels 8 --width 0.125 --channels 16"
                                      " --head-hidden 16 --input 64x64 --batch 2 --threads 1 --seed 3 -q");
      EXPECT_EQ(r.code, 0) << r.err;
      model = out;
    }
    return model;
  }
  TempDir tmp_;
};

TEST_F(DemoCli, TheWholeLoopWritesItsReportAndFiles) {
  const fs::path out = tmp_.path() / "out";
  const RunResult r = RunGraspkit("demo --model " + Quote(TinyModel()) + " --objects 2 --threads 1 -o " +
                                  Quote(out.string()) + " --json");
  if (r.code != 0 && r.err.find("EGL") != std::string::npos) GTEST_SKIP() << "no EGL here: " << r.err;
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = r.json();
  ASSERT_TRUE(j.contains("objects"));
  ASSERT_TRUE(j.contains("executed"));
  ASSERT_TRUE(j.contains("files"));
  ASSERT_TRUE(j["objects"].is_array());
  for (const nlohmann::json& o : j["objects"]) {
    for (const char* key : {"status", "grasp", "theta1_deg", "theta2_deg", "fused", "joints_rad", "scene_object"})
      EXPECT_TRUE(o.contains(key)) << key << " in " << o.dump();
  }
  if (!j["executed"].is_null()) {
    for (const char* key : {"object", "lifted", "peak_abs_mz_nm"}) EXPECT_TRUE(j["executed"].contains(key)) << key;
    EXPECT_TRUE(j["executed"]["lifted"].is_boolean());
  }
  EXPECT_EQ(j["scene_objects"].size(), 2u);
  ASSERT_GE(j["files"].size(), 2u);
  for (const nlohmann::json& f : j["files"]) EXPECT_GT(fs::file_size(f.get<std::string>()), 1000u) << f;
  EXPECT_TRUE(fs::exists(out / "grasps.png"));
  EXPECT_TRUE(fs::exists(out / "scene.png"));
}

// Issue 25 item 7: the shipped model on the demo's own table (4 objects, seed 1) finds the 4
// objects, each with its grasp centre on its own object and its object box over no other one.
// Checked on the label images the demo writes (the renderer's truth and the pipeline's objects),
// not on the demo's own verdict alone.
TEST_F(DemoCli, TheDefaultTableGivesFourObjectsEachGraspedOnItself) {
  const fs::path out = tmp_.path() / "four";
  const RunResult r = RunGraspkit("demo --threads 2 -o " + Quote(out.string()) + " --json");
  if (r.code != 0 && r.err.find("EGL") != std::string::npos) GTEST_SKIP() << "no EGL here: " << r.err;
  if (r.code == 1 && r.err.find("no such model file") != std::string::npos) GTEST_SKIP() << r.err;
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = r.json();
  EXPECT_EQ(j["object_source"], "depth");
  ASSERT_EQ(j["scene_objects"].size(), 4u);
  ASSERT_EQ(j["objects"].size(), 4u) << j["objects"].dump();
  const cv::Mat scene = cv::imread((out / "scene_labels.png").string(), cv::IMREAD_UNCHANGED);
  const cv::Mat objects = cv::imread((out / "objects.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(scene.type(), CV_8UC1);
  ASSERT_EQ(objects.type(), CV_16UC1);
  std::map<int, long> pixels;  // scene label (k + 1) -> rendered pixels
  for (int v = 0; v < scene.rows; ++v)
    for (int u = 0; u < scene.cols; ++u) ++pixels[scene.at<std::uint8_t>(v, u)];
  std::set<int> owners;
  for (const nlohmann::json& o : j["objects"]) {
    SCOPED_TRACE(o.dump());
    ASSERT_TRUE(o["grasp"].is_object());
    // Its own object: the scene label most of its pixels render.
    std::map<int, long> under;
    for (int v = 0; v < scene.rows; ++v)
      for (int u = 0; u < scene.cols; ++u)
        if (objects.at<std::uint16_t>(v, u) == o["label"].get<int>()) ++under[scene.at<std::uint8_t>(v, u)];
    int own = 0;
    for (const auto& [k, n] : under)
      if (k > 0 && k < 255 && (own == 0 || n > under[own])) own = k;
    ASSERT_GT(own, 0);
    owners.insert(own);
    const int gu = static_cast<int>(std::lround(o["grasp"]["x"].get<double>()));
    const int gv = static_cast<int>(std::lround(o["grasp"]["y"].get<double>()));
    EXPECT_EQ(scene.at<std::uint8_t>(gv, gu), own) << "the grasp centre is not on its own object";
    EXPECT_TRUE(o["grasp_on_own"].get<bool>());
    // Its object box (where the head gave it one) covers at most 5 % of any other object.
    EXPECT_TRUE(o["box_covers"].empty());
    if (o["box"].is_null()) continue;
    const nlohmann::json& b = o["box"];
    const RotatedBox box{b["x"].get<double>(), b["y"].get<double>(), b["w"].get<double>(), b["h"].get<double>(),
                         DegToRad(b["theta_deg"].get<double>()), 0.0};
    std::map<int, long> inside;
    for (int v = 0; v < scene.rows; ++v)
      for (int u = 0; u < scene.cols; ++u)
        if (box.Contains(u, v)) ++inside[scene.at<std::uint8_t>(v, u)];
    for (const auto& [k, n] : inside) {
      if (k == 0 || k == 255 || k == own) continue;
      EXPECT_LE(n, 0.05 * pixels[k]) << "the box covers " << n << " of scene object " << k - 1 << "'s " << pixels[k]
                                     << " px";
    }
  }
  EXPECT_EQ(owners.size(), 4u) << "two of the pipeline's objects are the same scene object";
}

TEST_F(DemoCli, OwnImageStopsAtTheJoints) {
  // The box demo's frame as the user's image.
  const RunResult box = RunGraspkit("demo --reference -o " + Quote(tmp_.path().string()));
  ASSERT_EQ(box.code, 0) << box.err;
  const auto in = [&](const char* name) { return Quote((tmp_.path() / name).string()); };
  const fs::path out = tmp_.path() / "own";
  const RunResult r = RunGraspkit("demo --model " + Quote(TinyModel()) + " --rgb " + in("r.png") + " --depth " +
                                  in("d.tiff") + " --camera " + in("camera.json") + " --hand-eye " + in("X_BC.json") +
                                  " --threads 1 -o " + Quote(out.string()) + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = r.json();
  EXPECT_TRUE(j["executed"].is_null());
  EXPECT_EQ(j["objects"].size(), 1u);  // a stage-1 model: the whole image is one object
  EXPECT_TRUE(fs::exists(out / "grasps.png"));
}

TEST_F(DemoCli, BoxDemoStaysReachable) {
  const RunResult r = RunGraspkit("demo --box --reference --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.json()["grasp_source"], "reference");
}

TEST_F(DemoCli, MissingModelNamesThePath) {
  const fs::path missing = tmp_.path() / "no" / "model.pt";
  const fs::path out = tmp_.path() / "never";
  ExpectOneLineError(RunGraspkit("demo --model " + Quote(missing.string()) + " -o " + Quote(out.string())), 1,
                     missing.string());
  EXPECT_FALSE(fs::exists(out));  // checked before anything is written
  ExpectOneLineError(RunGraspkit("demo --rgb x.png"), 2, "--depth");
  ExpectOneLineError(RunGraspkit("demo --box --objects 3"), 2, "--objects");
}

}  // namespace
}  // namespace graspkit::test
