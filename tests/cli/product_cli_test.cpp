// The product and the lab (issue 25): one screen of help per product command, the research
// protocol only in graspkit-lab, train's recipe file, --accurate on detect and eval.
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cli/cli_util.h"
#include "test_util.h"

namespace graspkit::test {
namespace {

bool BuiltWithNets() { return RunGraspkit("train --print-config").out.find("\"model\"") != std::string::npos; }
bool BuiltWithSim() { return RunGraspkit("--help").out.find("not in this build") == std::string::npos; }

// Every product command, as `graspkit CMD --help` takes it.
const std::vector<std::string> kProductCommands = {
    "detect", "train", "eval", "demo", "synth", "pose", "ik", "score", "draw", "dataset stats", "dataset masks",
    "dataset to-pred", "calibrate intrinsics", "calibrate hand-eye", "sim torque", "sim trials", "sim clutter",
    "sim render", "sim calibration-views",
};

TEST(ProductCli, EveryCommandsHelpFitsOneScreen) {
  for (const std::string& c : kProductCommands) {
    if (c.rfind("sim ", 0) == 0 && !BuiltWithSim()) continue;
    const RunResult r = RunGraspkit(c + " --help");
    ASSERT_EQ(r.code, 0) << c << ": " << r.err;
    const HelpSize s = MeasureHelp(r.out);
    EXPECT_LE(s.lines, 40) << "graspkit " << c << " --help:\n" << r.out;
    EXPECT_LE(s.options, 15) << "graspkit " << c << " --help:\n" << r.out;
  }
}

TEST(ProductCli, TheResearchProtocolIsTheLabs) {
  if (!BuiltWithNets()) GTEST_SKIP() << "built without the detector";
  for (const char* c : {"compare a b", "misses a", "folds-export a -o b", "bench ik"}) {
    const RunResult r = RunGraspkit(c);
    EXPECT_EQ(r.code, 2) << c << ": " << r.err;
    const RunResult help = RunLab(std::string(c).substr(0, std::string(c).find(' ')) + " --help");
    EXPECT_EQ(help.code, 0) << c << ": " << help.err;
  }
  TempDir dir;
  WriteSample(dir.path(), 100, true);
  const std::string data = " --data " + Quote(dir.path().string());
  for (const char* flag : {" --folds 2", " --score-into x", " --tta flips", " --zoom pool", " --variant selected"}) {
    ExpectOneLineError(RunGraspkit("eval" + data + flag), 2, std::string(flag).substr(1, std::string(flag).find(' ', 1) - 1));
  }
  const std::string rgb = Quote((dir.path() / "pcd0100r.png").string());
  for (const char* flag : {" --tta flips", " --zoom pool", " --top 3", " --variant stage1", " --mask-threshold 0.5"}) {
    EXPECT_EQ(RunGraspkit("detect " + rgb + flag).code, 2) << flag;
  }
  for (const char* flag : {" --width 0.5", " --lr 0.1", " --plot p.png", " --head-quality true"}) {
    EXPECT_EQ(RunGraspkit("train" + data + flag).code, 2) << flag;
  }
}

// --print-config writes the whole recipe; --config reads it back, or any part of it, strictly.
TEST(ProductCli, TrainReadsItsRecipeFromAStrictConfigFile) {
  if (!BuiltWithNets()) GTEST_SKIP() << "built without the detector";
  TempDir dir;
  const RunResult full = RunGraspkit("train --print-config");
  ASSERT_EQ(full.code, 0) << full.err;
  const nlohmann::json recipe = full.json();
  ASSERT_TRUE(recipe.contains("model") && recipe.contains("train"));
  const std::string file = (dir.path() / "recipe.json").string();
  std::ofstream(file) << recipe.dump(2);
  RunResult r = RunGraspkit("train --print-config --config " + Quote(file));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.json(), recipe);
  std::ofstream(file) << R"({"model": {"backbone_width": 0.25}, "train": {"lr": 0.02, "augment": {"colour": 0.1}}})";
  r = RunGraspkit("train --print-config --epochs 3 --config " + Quote(file));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.json()["model"]["backbone_width"], 0.25);
  EXPECT_EQ(r.json()["train"]["lr"], 0.02);
  EXPECT_EQ(r.json()["train"]["epochs"], 3);  // a flag given beats the file
  EXPECT_EQ(r.json()["train"]["augment"]["colour"], 0.1);
  EXPECT_EQ(r.json()["train"]["augment"]["rotation_deg"], recipe["train"]["augment"]["rotation_deg"]);
  std::ofstream(file) << R"({"train": {"learning_rate": 0.02}})";
  ExpectOneLineError(RunGraspkit("train --print-config --config " + Quote(file)), 1, "\"learning_rate\"");
  std::ofstream(file) << R"({"modle": {}})";
  ExpectOneLineError(RunGraspkit("train --print-config --config " + Quote(file)), 1, "\"modle\"");
  std::ofstream(file) << R"({"model": {"head_quality": true}})";
  ExpectOneLineError(RunGraspkit("train --print-config --config " + Quote(file)), 1, "head_quality");
  std::ofstream(file) << R"({"train": {"lr": -1}})";
  ExpectOneLineError(RunGraspkit("train --print-config --config " + Quote(file)), 1, "lr");
}

// detect and eval with --accurate: the mirrors and the zoom, named in the output.
TEST(ProductCli, AccurateIsTheMirrorsAndTheZoom) {
  if (!BuiltWithNets()) GTEST_SKIP() << "built without the detector";
  TempDir dir;
  for (int id = 100; id < 104; ++id) WriteSample(dir.path(), id, true);
  const std::string ckpt = Quote((dir.path() / "m.pt").string()), data = Quote(dir.path().string());
  RunResult r = RunLab("train --data " + data + " -o " + ckpt +
                       " --epochs 1 --width 0.125 --channels 16 --head-hidden 16 --input 64x64 --batch 2 --threads 1 -q");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string rgb = Quote((dir.path() / "pcd0100r.png").string());
  r = RunGraspkit("detect " + rgb + " --model " + ckpt + " --accurate --threads 1 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.json()["tta"], "flips");
  EXPECT_EQ(r.json()["zoom"]["mode"], "pool");
  EXPECT_TRUE(r.json()["accurate"].get<bool>());
  r = RunGraspkit("detect " + rgb + " --model " + ckpt + " --threads 1 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.json()["tta"], "none");
  r = RunGraspkit("eval --data " + data + " --model " + ckpt + " --accurate --threads 1 --json -q");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.json()["inference"], "fused+tta-flips+zoom-pool-obj2.1");
  EXPECT_EQ(r.json()["images"], 4);
  r = RunGraspkit("eval --data " + data + " --model " + ckpt + " --variant refined --threads 1 -q");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("top-1 accuracy"), std::string::npos) << r.out;
  // The lab takes --accurate too, but not with the raw levers it stands for.
  ExpectOneLineError(RunLab("eval --data " + data + " --model " + ckpt + " --accurate --tta flips"), 2, "--accurate");
}

}  // namespace
}  // namespace graspkit::test
