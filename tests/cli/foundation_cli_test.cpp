// The foundation commands: help/version, dataset, draw, score, pose, demo — and their errors.
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cli/cli_util.h"
#include "test_util.h"

namespace graspkit::test {
namespace {
namespace fs = std::filesystem;
using ::testing::HasSubstr;

TEST(Cli, HelpAndVersion) {
  const RunResult help = RunGraspkit("--help");
  EXPECT_EQ(help.code, 0);
  EXPECT_THAT(help.out, HasSubstr("dataset"));
  const RunResult version = RunGraspkit("--version");
  EXPECT_EQ(version.code, 0);
  EXPECT_THAT(version.out, HasSubstr("graspkit 0."));
  EXPECT_EQ(RunGraspkit("score --help").code, 0);
}

TEST(Cli, UsageErrorsExitTwo) {
  ExpectOneLineError(RunGraspkit("--frobnicate"), 2, "frobnicate");
  ExpectOneLineError(RunGraspkit("nosuchcommand"), 2, "nosuchcommand");
  ExpectOneLineError(RunGraspkit("score --pred x.json"), 2, "--data");
  EXPECT_EQ(RunGraspkit("").code, 2);
}

TEST(Cli, DatasetStatsOnFixtures) {
  TempDir tmp;
  WriteSample(tmp.path(), 101, true);
  WriteSample(tmp.path(), 102, false);
  std::ofstream(tmp.path() / "pcd0102cpos.txt", std::ios::app) << "NaN NaN\nNaN NaN\nNaN NaN\nNaN NaN\n";
  const RunResult r = RunGraspkit("dataset stats --json " + Quote(tmp.path()));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = r.json();
  EXPECT_EQ(j["images"], 2);
  EXPECT_EQ(j["positive"], 4);
  EXPECT_EQ(j["negative"], 1);
  EXPECT_EQ(j["skipped_nan"], 1);
  EXPECT_EQ(j["per_image"]["max"], 2.0);
  EXPECT_DOUBLE_EQ(j["w_px"]["min"].get<double>(), 20.0);
  EXPECT_TRUE(j["theta_deg"].contains("mean"));
  EXPECT_EQ(RunGraspkit("dataset stats " + Quote(tmp.path())).code, 0);
}

TEST(Cli, DatasetErrors) {
  TempDir tmp;
  ExpectOneLineError(RunGraspkit("dataset stats " + Quote(tmp.path() / "missing")), 1, "not a folder");
  ExpectOneLineError(RunGraspkit("dataset stats " + Quote(tmp.path())), 1, "no Cornell samples");
  WriteSample(tmp.path(), 5, true);
  ExpectOneLineError(RunGraspkit("dataset to-pred " + Quote(tmp.path()) + " -o x.json --shift '1 two'"), 2, "--shift");
  std::ofstream(tmp.path() / "pcd0005cpos.txt") << "1 2\n3 oops\n";
  ExpectOneLineError(RunGraspkit("dataset stats " + Quote(tmp.path())), 1, "pcd0005cpos.txt:2");
}

TEST(Cli, ScoreSelfIsOneAndShiftedIsZero) {
  TempDir tmp;
  WriteSample(tmp.path(), 11, true);
  WriteSample(tmp.path(), 12, true);
  const fs::path pred = tmp.path() / "pred.json", moved = tmp.path() / "moved.json";
  ASSERT_EQ(RunGraspkit("dataset to-pred " + Quote(tmp.path()) + " -o " + Quote(pred)).code, 0);
  ASSERT_EQ(RunGraspkit("dataset to-pred " + Quote(tmp.path()) + " -o " + Quote(moved) + " --shift '100 0'").code, 0);
  const RunResult self = RunGraspkit("score --json --pred " + Quote(pred) + " --data " + Quote(tmp.path()));
  ASSERT_EQ(self.code, 0) << self.err;
  EXPECT_EQ(self.json()["images"], 2);
  for (const char* j : {"0.25", "0.30", "0.35", "0.40"}) EXPECT_DOUBLE_EQ(self.json()["accuracy"][j].get<double>(), 1.0);
  const RunResult off = RunGraspkit("score --json --pred " + Quote(moved) + " --data " + Quote(tmp.path()));
  ASSERT_EQ(off.code, 0) << off.err;
  EXPECT_DOUBLE_EQ(off.json()["accuracy"]["0.25"].get<double>(), 0.0);
  EXPECT_EQ(RunGraspkit("score --pred " + Quote(pred) + " --data " + Quote(tmp.path())).code, 0);
  // A prediction file that leaves an image out: that image counts as wrong.
  std::ofstream(tmp.path() / "one.json") << "{\"pcd0011\": [{\"x\": 20, \"y\": 23, \"w\": 20, \"h\": 6, \"theta_deg\": 0}]}";
  const RunResult half = RunGraspkit("score --json --pred " + Quote(tmp.path() / "one.json") + " --data " + Quote(tmp.path()));
  ASSERT_EQ(half.code, 0) << half.err;
  EXPECT_EQ(half.json()["images"], 2);
  EXPECT_EQ(half.json()["unpredicted"], 1);
  EXPECT_DOUBLE_EQ(half.json()["accuracy"]["0.25"].get<double>(), 0.5);
}

TEST(Cli, ScoreErrors) {
  TempDir tmp;
  WriteSample(tmp.path(), 11, true);
  const fs::path pred = tmp.path() / "pred.json";
  const std::string data = " --data " + Quote(tmp.path());
  ExpectOneLineError(RunGraspkit("score --pred " + Quote(pred) + data), 1, "file not found");
  std::ofstream(pred) << "{\"pcd0011\": [{\"x\": 1, \"y\": 2";
  ExpectOneLineError(RunGraspkit("score --pred " + Quote(pred) + data), 1, "invalid JSON");
  std::ofstream(pred) << "{\"pcd0011\": [{\"x\": 1e400, \"y\": 2, \"w\": 3, \"h\": 4, \"theta_deg\": 0}]}";
  ExpectOneLineError(RunGraspkit("score --pred " + Quote(pred) + data), 1, "invalid JSON");
  std::ofstream(pred) << "{\"pcd0999\": []}";
  ExpectOneLineError(RunGraspkit("score --pred " + Quote(pred) + data), 1, "pcd0999");
  std::ofstream(pred) << "{\"pcd0011\": [{\"x\": 1, \"y\": 2, \"w\": 3, \"h\": 4}]}";
  ExpectOneLineError(RunGraspkit("score --pred " + Quote(pred) + data), 1, "theta_deg");
  std::ofstream(pred) << "{\"pcd0011\": [{\"x\": 1, \"y\": 2, \"w\": 3, \"h\": 4, \"theta\": 0, \"theta_deg\": 0}]}";
  ExpectOneLineError(RunGraspkit("score --pred " + Quote(pred) + data), 1, "unknown key \"theta\"");
  std::ofstream(pred) << "[1, 2]";
  ExpectOneLineError(RunGraspkit("score --pred " + Quote(pred) + data), 1, "expected an object");
  // Issue 25 item 8: unknown keys, in a grasp or beside the sample names, are errors naming them.
  std::ofstream(pred) << "{\"pcd0011\": [{\"x\": 1, \"y\": 2, \"w\": 3, \"h\": 4, \"theta_deg\": 0, \"rank\": 1}]}";
  ExpectOneLineError(RunGraspkit("score --pred " + Quote(pred) + data), 1,
                     pred.string() + ": pcd0011[0]: unknown key \"rank\"");
  std::ofstream(pred) << "{\"pcd0011\": [], \"model\": []}";
  ExpectOneLineError(RunGraspkit("score --pred " + Quote(pred) + data), 1,
                     pred.string() + ": sample \"model\" is not in the data");
  std::ofstream(pred) << "{\"pcd0011\": [], \"model\": \"default.pt\"}";
  ExpectOneLineError(RunGraspkit("score --pred " + Quote(pred) + data), 1, "model: expected an array of grasps");
  // An empty ranked list is a wrong answer, not an error.
  std::ofstream(pred) << "{\"pcd0011\": []}";
  const RunResult r = RunGraspkit("score --json --pred " + Quote(pred) + data);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_DOUBLE_EQ(r.json()["accuracy"]["0.25"].get<double>(), 0.0);
}

// Several --data folders are pooled; a sample name in two of them is an error naming both.
TEST(Cli, ScorePoolsSeveralFolders) {
  TempDir tmp;
  const fs::path a = tmp.path() / "a", b = tmp.path() / "b";
  fs::create_directories(a);
  fs::create_directories(b);
  WriteSample(a, 11, true);
  WriteSample(b, 12, false);
  WriteSample(b, 13, false);
  // Right on a's image and one of b's, shifted off on the other.
  std::ofstream(tmp.path() / "pred.json")
      << "{\"pcd0011\": [{\"x\": 20, \"y\": 23, \"w\": 20, \"h\": 6, \"theta_deg\": 0}],"
         " \"pcd0012\": [{\"x\": 20, \"y\": 23, \"w\": 20, \"h\": 6, \"theta_deg\": 0}],"
         " \"pcd0013\": [{\"x\": 120, \"y\": 23, \"w\": 20, \"h\": 6, \"theta_deg\": 0}]}";
  const std::string pred = " --pred " + Quote(tmp.path() / "pred.json");
  const RunResult r = RunGraspkit("score --json" + pred + " --data " + Quote(a) + " " + Quote(b));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.json()["images"], 3);
  EXPECT_EQ(r.json()["unpredicted"], 0);
  EXPECT_NEAR(r.json()["accuracy"]["0.25"].get<double>(), 2.0 / 3.0, 1e-12);
  // --data given twice pools too.
  const RunResult twice = RunGraspkit("score --json" + pred + " --data " + Quote(a) + " --data " + Quote(b));
  ASSERT_EQ(twice.code, 0) << twice.err;
  EXPECT_EQ(twice.json(), r.json());
  // One folder alone: a prediction for an image of the other is not in the data.
  ExpectOneLineError(RunGraspkit("score" + pred + " --data " + Quote(a)), 1, "\"pcd0012\" is not in the data");
  // The same name in two folders.
  WriteSample(b, 11, false);
  ExpectOneLineError(RunGraspkit("score" + pred + " --data " + Quote(a) + " " + Quote(b)), 1,
                     "image id pcd0011 appears twice: " + (a / "pcd0011r.png").string() + " and " +
                         (b / "pcd0011r.png").string());
  ExpectOneLineError(RunGraspkit("score" + pred + " --data " + Quote(a) + " " + Quote(a)), 1, "appears twice");
}

TEST(Cli, DrawWritesAndKeepsOldOutputOnError) {
  TempDir tmp;
  WriteSample(tmp.path(), 21, true);
  const fs::path out = tmp.path() / "out.png";
  const std::string rgb = Quote(tmp.path() / "pcd0021r.png");
  RunResult r = RunGraspkit("draw " + rgb + " " + Quote(tmp.path() / "pcd0021cpos.txt") + " -o " + Quote(out));
  ASSERT_EQ(r.code, 0) << r.err;
  ASSERT_TRUE(fs::exists(out));
  const auto size = fs::file_size(out);
  std::ofstream(tmp.path() / "bad.txt") << "1 2\n3\n";
  ExpectOneLineError(RunGraspkit("draw " + rgb + " " + Quote(tmp.path() / "bad.txt") + " -o " + Quote(out)), 1,
                     "bad.txt:2");
  EXPECT_EQ(fs::file_size(out), size);
  ExpectOneLineError(RunGraspkit("draw " + Quote(tmp.path() / "none.png") + " " +
                                 Quote(tmp.path() / "pcd0021cpos.txt") + " -o " + Quote(out)),
                     1, "image not found");
  ExpectOneLineError(RunGraspkit("draw " + rgb + " " + Quote(tmp.path() / "pcd0021cpos.txt") + " -o " +
                                 Quote(tmp.path() / "out.xyz")),
                     2, ".xyz is not an image file name");  // a command-line mistake
  std::ofstream(tmp.path() / "g.json") << "[{\"x\": 30, \"y\": 20, \"w\": 20, \"h\": 8, \"theta_deg\": 45}]";
  r = RunGraspkit("draw --json " + rgb + " " + Quote(tmp.path() / "g.json") + " -o " + Quote(out));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.json()["drawn"], 1);
  // Issue 25 item 8: a label JSON with a key nobody reads is an error naming it, and nothing is drawn.
  const auto drawn = fs::file_size(out);
  const fs::path bad = tmp.path() / "bad.json";
  std::ofstream(bad) << "[{\"x\": 30, \"y\": 20, \"w\": 20, \"h\": 8, \"theta_deg\": 45, \"label\": 3}]";
  const std::string draw_bad = "draw " + rgb + " " + Quote(bad) + " -o " + Quote(out);
  ExpectOneLineError(RunGraspkit(draw_bad), 1, bad.string() + "[0]: unknown key \"label\"");
  std::ofstream(bad) << "{\"pcd0021\": [{\"x\": 30, \"y\": 20, \"w\": 20, \"h\": 8, \"theta_deg\": 45}]}";
  ExpectOneLineError(RunGraspkit(draw_bad), 1, bad.string() + ": expected an array of grasps, got object");
  std::ofstream(bad) << "[{\"x\": 30, \"y\": 20, \"w\": 20, \"h\": 8, \"theta\": 45}]";
  ExpectOneLineError(RunGraspkit(draw_bad), 1, "unknown key \"theta\"; missing key \"theta_deg\"");
  EXPECT_EQ(fs::file_size(out), drawn);
}

class PoseCli : public ::testing::Test {
 protected:
  void SetUp() override {
    const RunResult r = RunGraspkit("demo --reference -o " + Quote(tmp_.path()));
    ASSERT_EQ(r.code, 0) << r.err;
    const RunResult j = RunGraspkit("demo --reference --json");
    ASSERT_EQ(j.code, 0) << j.err;
    demo_ = j.json();
  }
  std::string Args(const std::string& grasp, const fs::path& depth) const {
    return "pose --json --grasp " + Quote(grasp) + " --depth " + Quote(depth) + " --camera " +
           Quote(tmp_.path() / "camera.json") + " --hand-eye " + Quote(tmp_.path() / "X_BC.json");
  }
  std::string DemoGrasp() const {
    const auto& g = demo_["grasp"];
    return std::to_string(g["x"].get<double>()) + " " + std::to_string(g["y"].get<double>()) + " " +
           std::to_string(g["w"].get<double>()) + " " + std::to_string(g["h"].get<double>()) + " " +
           std::to_string(g["theta_deg"].get<double>());
  }
  TempDir tmp_;
  nlohmann::json demo_;
};

TEST_F(PoseCli, MatchesTheDemo) {
  const RunResult r = RunGraspkit(Args(DemoGrasp(), tmp_.path() / "d.tiff"));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = r.json();
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(j["p_BG_m"][i].get<double>(), demo_["true_p_BG_m"][i].get<double>(), 2e-3);
  EXPECT_LT(demo_["position_error_m"].get<double>(), 2e-3);
  EXPECT_NEAR(j["R_BG"][2][2].get<double>(), -1.0, 1e-9);  // approach straight down
  EXPECT_GT(j["depth_valid_pixels"].get<int>(), 0);
  EXPECT_EQ(demo_["q_rad"].size(), 6u);
  EXPECT_GE(demo_["ik_branches"].get<int>(), 1);
  ExpectOneLineError(RunGraspkit("demo --robot ur6"), 2, "ur6");
}

// The box demo runs the whole pipeline: the shipped detector's best grasp → base frame → joints.
TEST_F(PoseCli, DemoGraspsWithTheDetector) {
  const RunResult r = RunGraspkit("demo --box --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = r.json();
  EXPECT_EQ(demo_["grasp_source"], "reference");
  if (j["grasp_source"] == "reference") GTEST_SKIP() << "built without the detector";
  EXPECT_EQ(j["grasp_source"], "detector");
  // Across the box near its centre (the detector's rectangle is wider than the tight reference).
  EXPECT_LT(j["detector"]["angle_to_reference_deg"].get<double>(), 15.0) << j.dump();
  EXPECT_LT(j["detector"]["centre_offset_px"].get<double>(), 30.0) << j.dump();
  EXPECT_LT(j["position_error_m"].get<double>(), 0.03);
  EXPECT_EQ(j["q_rad"].size(), 6u);
  ExpectOneLineError(RunGraspkit("demo --model " + Quote(tmp_.path() / "none.pt")), 1, "none.pt");
  ExpectOneLineError(RunGraspkit("demo --reference --model m.pt"), 2, "--reference");
}

TEST_F(PoseCli, Errors) {
  const fs::path depth = tmp_.path() / "d.tiff";
  ExpectOneLineError(RunGraspkit(Args("1 2 3", depth)), 2, "5 numbers");
  ExpectOneLineError(RunGraspkit(Args("1 2 3 4 abc", depth)), 2, "\"abc\"");
  ExpectOneLineError(RunGraspkit(Args("900 20 30 10 0", depth)), 2, "outside");
  // A grasp of no size: no opening to send (it printed an opening of 0 m before issue 25).
  ExpectOneLineError(RunGraspkit(Args("336 191 0 0 0", depth)), 2,
                     "--grasp: w and h must be > 0, got \"336 191 0 0 0\"");
  ExpectOneLineError(RunGraspkit(Args("336 191 30 0 0", depth)), 2, "w and h must be > 0");
  ExpectOneLineError(RunGraspkit(Args(DemoGrasp(), tmp_.path() / "none.tiff")), 1, "none.tiff");
  // A grasp on the NaN hole with a window smaller than the hole: no valid depth.
  ExpectOneLineError(RunGraspkit(Args(DemoGrasp(), depth) + " --window 1"), 1, "no valid depth");
  // Zero depth everywhere.
  cv::imwrite((tmp_.path() / "zero.tiff").string(), cv::Mat(480, 640, CV_32FC1, cv::Scalar(0)));
  ExpectOneLineError(RunGraspkit(Args("320 240 30 10 0", tmp_.path() / "zero.tiff")), 1, "no valid depth");
  // An image of the wrong size.
  cv::imwrite((tmp_.path() / "small.tiff").string(), cv::Mat(240, 320, CV_32FC1, cv::Scalar(0.7)));
  ExpectOneLineError(RunGraspkit(Args("100 100 30 10 0", tmp_.path() / "small.tiff")), 1, "expected 640x480");
  // A hand-eye transform whose rotation is not a rotation.
  std::ofstream(tmp_.path() / "X_BC.json") << "{\"X_BC\": [[2,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}";
  ExpectOneLineError(RunGraspkit(Args("320 240 30 10 0", depth)), 1, "orthonormal");
  // A camera file with a misspelt key.
  std::ofstream(tmp_.path() / "camera.json") << "{\"fx\": 600, \"fy\": 600, \"cx\": 320, \"cy\": 240, "
                                                "\"width\": 640, \"heigth\": 480}";
  ExpectOneLineError(RunGraspkit(Args("320 240 30 10 0", depth)), 1, "heigth");
}

// The shared Cornell data (skipped when absent).
TEST(CliShared, StatsAndScoreOnCornell01) {
  const fs::path root = fs::path(GRASPKIT_SHARED_DIR) / "data" / "cornell";
  if (!fs::exists(root / "01")) GTEST_SKIP() << "no Cornell data at " << root;
  const RunResult stats = RunGraspkit("dataset stats --json " + Quote(root));
  ASSERT_EQ(stats.code, 0) << stats.err;
  EXPECT_EQ(stats.json()["images"], 100);
  EXPECT_EQ(stats.json()["skipped_nan"], 1);
  TempDir tmp;
  const fs::path pred = tmp.path() / "pred.json", moved = tmp.path() / "moved.json";
  ASSERT_EQ(RunGraspkit("dataset to-pred " + Quote(root) + " -o " + Quote(pred)).code, 0);
  ASSERT_EQ(RunGraspkit("dataset to-pred " + Quote(root) + " -o " + Quote(moved) + " --shift '100 100'").code, 0);
  const RunResult self = RunGraspkit("score --json --pred " + Quote(pred) + " --data " + Quote(root));
  ASSERT_EQ(self.code, 0) << self.err;
  EXPECT_EQ(self.json()["images"], 100);
  EXPECT_DOUBLE_EQ(self.json()["accuracy"]["0.25"].get<double>(), 1.0);
  const RunResult off = RunGraspkit("score --json --pred " + Quote(moved) + " --data " + Quote(root));
  ASSERT_EQ(off.code, 0) << off.err;
  EXPECT_DOUBLE_EQ(off.json()["accuracy"]["0.25"].get<double>(), 0.0);
}

}  // namespace
}  // namespace graspkit::test
