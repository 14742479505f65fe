// graspkit detect as the whole chain (issue 12 item 6) and eval --variant (item 7), with the
// shipped model models/default.pt on the demo's scene: the per-object JSON schema, the variants,
// background suppression and the bad inputs. What holds for a model without stage-2 heads (one
// object, θ2 null, nothing fused, every variant stage 1's grasp) is checked on a tiny stage-1
// model the suite trains for itself. Skips in a build without the detector or the model file.
#include <cmath>
#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "cli/cli_util.h"
#include "test_util.h"

namespace graspkit::test {
namespace {
namespace fs = std::filesystem;
using ::testing::HasSubstr;

const fs::path kShippedModel = fs::path(GRASPKIT_SOURCE_DIR) / "models" / "default.pt";

class DetectStage2Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    if (RunGraspkit("detect --help").out.find("not built") != std::string::npos) {
      GTEST_SKIP() << "built without the detector";
    }
    if (!fs::is_regular_file(kShippedModel)) GTEST_SKIP() << kShippedModel << " is not there";
    const RunResult r = RunGraspkit("demo --reference -o " + Quote(tmp_.path()));
    ASSERT_EQ(r.code, 0) << r.err;
  }
  std::string In(const std::string& name) const { return Quote((tmp_.path() / name).string()); }
  // `detect` on the demo's image with the shipped model; `extra` adds flags.
  RunResult Detect(const std::string& extra, const std::string& rgb = "r.png") const {
    return RunLab("detect " + In(rgb) + " --model " + Quote(kShippedModel.string()) + " --threads 1" + extra);
  }
  std::string Rig(const std::string& depth = "d.tiff") const {
    return " --depth " + In(depth) + " --camera " + In("camera.json") + " --hand-eye " + In("X_BC.json");
  }
  // A tiny model without stage-2 heads, trained once for the suite (a few seconds).
  static std::string StageOneModel() {
    static TempDir dir;
    static std::string model;
    if (model.empty()) {
      for (int id = 100; id < 104; ++id) WriteSample(dir.path(), id, true);
      const std::string out = (dir.path() / "stage1.pt").string();
      const RunResult r = RunLab("train --data " + Quote(dir.path().string()) + " -o " + Quote(out) +
                                      " --epochs 1 --seg-channels 0 --center-channels 0 --width 0.125 --channels 16"
                                      " --head-hidden 16 --input 64x64 --batch 2 --threads 1 --seed 3 -q");
      EXPECT_EQ(r.code, 0) << r.err;
      model = out;
    }
    return model;
  }
  RunResult DetectStageOne(const std::string& extra) const {
    return RunLab("detect " + In("r.png") + " --model " + Quote(StageOneModel()) + " --threads 1" + extra);
  }
  TempDir tmp_;
};

// The first object that has a grasp.
nlohmann::json FirstWithGrasp(const nlohmann::json& objects) {
  for (const nlohmann::json& o : objects) {
    if (o["grasp"].is_object()) return o;
  }
  ADD_FAILURE() << "no object with a grasp in " << objects.dump();
  return objects.empty() ? nlohmann::json::object() : objects[0];
}

// Every per-object key, null where this object has no such part.
void ExpectObjectSchema(const nlohmann::json& o) {
  for (const char* key : {"grasp", "score", "theta1_deg", "theta2_deg", "theta_deg", "fused", "theta3_deg", "refined",
                          "mask_area_px", "box", "position_base_m", "rpy_base_deg", "opening_m", "joints_rad", "status", "reason"}) {
    EXPECT_TRUE(o.contains(key)) << key << " in " << o.dump();
  }
  ASSERT_TRUE(o["grasp"].is_object()) << o.dump();
  for (const char* key : {"x", "y", "w", "h", "theta_deg"}) EXPECT_TRUE(o["grasp"][key].is_number()) << key;
  EXPECT_TRUE(o["score"].is_number());
}

TEST_F(DetectStage2Cli, ImageOnlyGivesTheImagePartAndSaysWhy) {
  const std::string png = (tmp_.path() / "out.png").string();
  const RunResult r = Detect(" --json -o " + Quote(png));
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = r.json();
  ASSERT_GE(j["objects"].size(), 1u) << j.dump();
  const nlohmann::json o = FirstWithGrasp(j["objects"]);
  ExpectObjectSchema(o);
  // θ2 and the box come together; fused means the angle is θ2, else θ1.
  EXPECT_EQ(o["theta2_deg"].is_null(), o["box"].is_null());
  const double theta = o["theta_deg"].get<double>();
  EXPECT_DOUBLE_EQ(theta, o["fused"].get<bool>() ? o["theta2_deg"].get<double>() : o["theta1_deg"].get<double>());
  EXPECT_DOUBLE_EQ(o["grasp"]["theta_deg"].get<double>(), theta);
  EXPECT_GE(o["mask_area_px"].get<int>(), 0);
  for (const char* key : {"position_base_m", "rpy_base_deg", "opening_m", "joints_rad"}) {
    EXPECT_TRUE(o[key].is_null()) << key;
  }
  EXPECT_EQ(o["status"], "image_only");
  EXPECT_THAT(o["reason"].get<std::string>(), HasSubstr("no depth image"));
  // The top-level fields: today's, and the stage-2 ones.
  EXPECT_EQ(j["variant"], "fused");
  EXPECT_TRUE(j["foreground_fraction"].is_null());
  EXPECT_LE(j["grasps"].size(), 5u);
  ASSERT_GE(j["grasps"].size(), 1u);
  for (const char* key : {"detect", "plan", "total"}) EXPECT_TRUE(j["ms"][key].is_number()) << key;
  EXPECT_GE(j["ms"]["total"].get<double>(), j["ms"]["detect"].get<double>());
  EXPECT_TRUE(j["model_ms"].is_number());
  EXPECT_TRUE(j["plan_ms"].is_number());
  EXPECT_EQ(j["output"], png);
  const cv::Mat drawn = cv::imread(png), image = cv::imread((tmp_.path() / "r.png").string());
  ASSERT_EQ(drawn.size(), image.size());
  EXPECT_GT(cv::norm(drawn, image, cv::NORM_L1), 0.0);  // the grasp is drawn
}

// Without stage-2 heads: one object, the top-ranked grasp, θ2 null, nothing fused.
TEST_F(DetectStage2Cli, AStageOneModelGivesOneObjectWithTheTopGrasp) {
  const RunResult r = DetectStageOne(" --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = r.json();
  ASSERT_EQ(j["objects"].size(), 1u) << j.dump();
  const nlohmann::json& o = j["objects"][0];
  EXPECT_TRUE(o["theta2_deg"].is_null());
  EXPECT_TRUE(o["box"].is_null());
  EXPECT_FALSE(o["fused"].get<bool>());
  EXPECT_EQ(o["mask_area_px"], 0);
  if (o["grasp"].is_object()) {
    ExpectObjectSchema(o);
    EXPECT_DOUBLE_EQ(o["theta_deg"].get<double>(), o["theta1_deg"].get<double>());
    EXPECT_DOUBLE_EQ(j["grasps"][0]["x"].get<double>(), o["grasp"]["x"].get<double>());  // the top-ranked
  }
}

TEST_F(DetectStage2Cli, WithDepthCameraHandEyeAndRobotEveryPartIsThere) {
  const RunResult r = Detect(Rig() + " --robot ur5 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json o = FirstWithGrasp(r.json()["objects"]);
  ExpectObjectSchema(o);
  EXPECT_EQ(o["status"], "ok") << o.dump();
  EXPECT_EQ(o["reason"], "");
  EXPECT_EQ(o["position_base_m"].size(), 3u);
  EXPECT_EQ(o["rpy_base_deg"].size(), 3u);
  EXPECT_GT(o["opening_m"].get<double>(), 0.0);
  EXPECT_EQ(o["joints_rad"].size(), 6u);
  // Without a robot: the pose, no joints, and the status says so.
  const nlohmann::json pose_only = FirstWithGrasp(Detect(Rig() + " --json").json()["objects"]);
  EXPECT_EQ(pose_only["status"], "pose_only");
  EXPECT_EQ(pose_only["position_base_m"].size(), 3u);
  EXPECT_TRUE(pose_only["joints_rad"].is_null());
  // The text form names the object, its grasp and its status.
  const RunResult text = Detect(Rig() + " --robot ur5");
  ASSERT_EQ(text.code, 0) << text.err;
  EXPECT_THAT(text.out, HasSubstr("variant fused"));
  EXPECT_THAT(text.out, ::testing::ContainsRegex("object [0-9]+: ok"));
  EXPECT_THAT(text.out, HasSubstr("joints (deg)"));
}

TEST_F(DetectStage2Cli, EveryVariantGivesStageOnesGraspWithoutStageTwoHeads) {
  const nlohmann::json fused = DetectStageOne(" --json").json()["objects"][0]["grasp"];
  for (const char* v : {"stage1", "selected", "refined"}) {
    const RunResult r = DetectStageOne(std::string(" --json --variant ") + v);
    ASSERT_EQ(r.code, 0) << v << ": " << r.err;
    EXPECT_EQ(r.json()["variant"], v);
    EXPECT_EQ(r.json()["objects"][0]["grasp"], fused) << v;
  }
  ExpectOneLineError(Detect(" --variant fusion"), 2, "--variant");
}

// The refined variant: the fused grasp, its angle the mask's θ3 where the two agree, centred on
// the object's chord; and test-time augmentation, reported in the JSON.
TEST_F(DetectStage2Cli, RefinedVariantAndTestTimeAugmentation) {
  const RunResult r = Detect(" --json --variant refined");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = r.json();
  EXPECT_EQ(j["variant"], "refined");
  EXPECT_EQ(j["tta"], "none");
  const nlohmann::json o = FirstWithGrasp(j["objects"]);
  ExpectObjectSchema(o);
  if (o["refined"].get<bool>()) {
    EXPECT_NEAR(o["theta_deg"].get<double>(), o["theta3_deg"].get<double>(), 1e-9);
  } else if (!o["fused"].get<bool>()) {
    EXPECT_DOUBLE_EQ(o["theta_deg"].get<double>(), o["theta1_deg"].get<double>());
  }
  const RunResult flip = Detect(" --json --tta flips");
  ASSERT_EQ(flip.code, 0) << flip.err;
  EXPECT_EQ(flip.json()["tta"], "flips");
  ASSERT_GE(flip.json()["grasps"].size(), 1u);
  ExpectOneLineError(Detect(" --tta mirror"), 2, "--tta");
  // The zoomed second pass, with and without the mirrors; a bad window is refused by name.
  const RunResult zoom = Detect(" --json --tta flips --zoom pool");
  ASSERT_EQ(zoom.code, 0) << zoom.err;
  EXPECT_EQ(zoom.json()["zoom"]["mode"], "pool");
  ASSERT_GE(zoom.json()["grasps"].size(), 1u);
  ExpectOneLineError(Detect(" --zoom replace"), 2, "--zoom");  // removed: docs/experiments/not-kept.md
  // The mask's threshold and smallest object: a threshold that keeps every pixel still runs; bad
  // values are refused by name.
  const RunResult low = Detect(" --json --mask-threshold 0 --min-object-px 50");
  ASSERT_EQ(low.code, 0) << low.err;
  ExpectOneLineError(Detect(" --mask-threshold 1.5"), 2, "--mask-threshold");
  ExpectOneLineError(Detect(" --mask-threshold nan"), 2, "--mask-threshold");
  ExpectOneLineError(Detect(" --min-object-px 0"), 2, "--min-object-px");
}

TEST_F(DetectStage2Cli, ABackgroundMasksTheImageAndIsReported) {
  // An empty scene of another colour everywhere: everything is foreground.
  ASSERT_TRUE(cv::imwrite((tmp_.path() / "bg.png").string(), cv::Mat(480, 640, CV_8UC3, cv::Scalar(255, 0, 255))));
  const RunResult r = Detect(" --json --background " + In("bg.png"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_GT(r.json()["foreground_fraction"].get<double>(), 0.9);
  // The scene itself as the background: nothing is left, and nothing crashes.
  const RunResult same = Detect(" --json --background " + In("r.png"));
  ASSERT_EQ(same.code, 0) << same.err;
  EXPECT_DOUBLE_EQ(same.json()["foreground_fraction"].get<double>(), 0.0);
}

// --objects depth: the demo's box is what stands above its table, one object with a pose.
TEST_F(DetectStage2Cli, ObjectsFromDepthAreWhatStandsOnTheTable) {
  const RunResult r = Detect(Rig() + " --objects depth --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = r.json();
  EXPECT_EQ(j["object_source"], "depth");
  ASSERT_EQ(j["objects"].size(), 1u) << j["objects"].dump();
  const nlohmann::json o = FirstWithGrasp(j["objects"]);
  ExpectObjectSchema(o);
  EXPECT_EQ(o["status"], "pose_only") << o.dump();
  EXPECT_GT(o["mask_area_px"].get<int>(), 1000);
  // The text form says where the objects came from.
  EXPECT_THAT(Detect(Rig() + " --objects depth").out, HasSubstr("(from depth)"));
  // Without depth, or with a bad name or height: usage errors naming the flag.
  ExpectOneLineError(Detect(" --objects depth"), 2, "--objects depth needs --depth");
  ExpectOneLineError(Detect(Rig() + " --objects lidar"), 2, "lidar");
  ExpectOneLineError(Detect(Rig() + " --objects depth --object-height-mm 0"), 2, "--object-height-mm");
  ExpectOneLineError(Detect(Rig() + " --objects mask --object-height-mm 3"), 2, "--object-height-mm");
  ExpectOneLineError(Detect(Rig() + " --objects depth --variant stage1"), 2, "--variant stage1");
}

TEST_F(DetectStage2Cli, BadInputsAreOneLineErrors) {
  // A background of another size names both sizes.
  ASSERT_TRUE(cv::imwrite((tmp_.path() / "small.png").string(), cv::Mat(240, 320, CV_8UC3, cv::Scalar(0, 0, 0))));
  RunResult r = Detect(" --background " + In("small.png"));
  ExpectOneLineError(r, 1, "the background image is 320x240, the colour image 640x480");
  // An RGB image of another size than the depth.
  const cv::Mat image = cv::imread((tmp_.path() / "r.png").string());
  cv::Mat half;
  cv::resize(image, half, cv::Size(320, 240));
  ASSERT_TRUE(cv::imwrite((tmp_.path() / "half.png").string(), half));
  ExpectOneLineError(Detect(Rig(), "half.png"), 1, "the depth image is 640x480, the colour image 320x240");
  // A camera file that is not there names it.
  r = RunLab("detect " + In("r.png") + " --model " + Quote(kShippedModel.string()) + " --depth " + In("d.tiff") +
                  " --camera " + In("none.json") + " --hand-eye " + In("X_BC.json"));
  ExpectOneLineError(r, 1, "none.json");
  // A missing background image too.
  ExpectOneLineError(Detect(" --background " + In("none.png")), 1, "none.png");
}

TEST_F(DetectStage2Cli, NanDepthAtTheGraspIsTheObjectsStatusNotACrash) {
  const RunResult first = Detect(" --json");
  ASSERT_EQ(first.code, 0) << first.err;
  const nlohmann::json target = FirstWithGrasp(first.json()["objects"]);
  const nlohmann::json g = target["grasp"];
  const int u = static_cast<int>(std::lround(g["x"].get<double>())), v = static_cast<int>(std::lround(g["y"].get<double>()));
  cv::Mat depth = cv::imread((tmp_.path() / "d.tiff").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(depth.type(), CV_32FC1);
  const cv::Rect hole = cv::Rect(u - 20, v - 20, 41, 41) & cv::Rect(0, 0, depth.cols, depth.rows);
  depth(hole).setTo(std::nanf(""));
  ASSERT_TRUE(cv::imwrite((tmp_.path() / "d_nan.tiff").string(), depth));
  const RunResult r = Detect(Rig("d_nan.tiff") + " --robot ur5 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  nlohmann::json o;
  const nlohmann::json all = r.json();
  for (const nlohmann::json& c : all["objects"]) {
    if (c["label"] == target["label"]) o = c;
  }
  EXPECT_EQ(o["status"], "no_depth") << o.dump();
  EXPECT_THAT(o["reason"].get<std::string>(), HasSubstr("no valid depth"));
  EXPECT_TRUE(o["position_base_m"].is_null());
  EXPECT_TRUE(o["joints_rad"].is_null());
  EXPECT_TRUE(o["grasp"].is_object());
}

// eval --variant: the default is the full pipeline's grasp, which for a model without stage-2
// heads is stage 1's top-1, so every number stays what it was.
TEST_F(DetectStage2Cli, EvalVariantsScoreTheSameForAStageOneModel) {
  const fs::path data = tmp_.path() / "cornell";
  fs::create_directories(data);
  for (int id = 100; id < 104; ++id) WriteSample(data, id, true);
  const std::string cmd =
      "eval --data " + Quote(data.string()) + " --model " + Quote(StageOneModel()) + " --eval-threads 1 --json -q";
  const RunResult plain = RunLab(cmd);
  ASSERT_EQ(plain.code, 0) << plain.err;
  const nlohmann::json base = plain.json();
  EXPECT_EQ(base["variant"], "fused");
  ASSERT_TRUE(base["angle_error_deg"].is_object()) << base.dump();
  const double mean = base["angle_error_deg"]["mean"].get<double>(), p95 = base["angle_error_deg"]["p95"].get<double>();
  EXPECT_GE(mean, 0.0);
  EXPECT_LE(mean, 90.0);
  EXPECT_GE(p95, 0.0);
  EXPECT_LE(p95, 90.0);
  for (const char* v : {"stage1", "selected", "fused", "refined"}) {
    const RunResult r = RunLab(cmd + " --variant " + v);
    ASSERT_EQ(r.code, 0) << v << ": " << r.err;
    const nlohmann::json j = r.json();
    EXPECT_EQ(j["variant"], v);
    EXPECT_EQ(j["accuracy"], base["accuracy"]) << v;
    EXPECT_EQ(j["angle_error_deg"], base["angle_error_deg"]) << v;
    EXPECT_EQ(j["images"], base["images"]) << v;
  }
  ExpectOneLineError(RunLab(cmd + " --variant best"), 2, "--variant");
  // --score-into scores a fold run's checkpoints: it needs --folds.
  ExpectOneLineError(RunLab(cmd + " --variant stage1 --score-into " + Quote((data / "x").string())), 2,
                     "--score-into");
}

}  // namespace
}  // namespace graspkit::test
