// graspkit synth: a folder that dataset, to-pred and score read, progress on stderr, and one
// clear line for bad input, with nothing written or lost.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <map>

#include "cli/cli_util.h"
#include "test_util.h"

namespace graspkit::test {
namespace {
namespace fs = std::filesystem;
using ::testing::HasSubstr;

class SynthCli : public ::testing::Test {
 protected:
  void SetUp() override {
    const RunResult help = RunGraspkit("synth --help");
    if (help.out.find("not in this build") != std::string::npos)
      GTEST_SKIP() << "graspkit was built without the sim layer";
  }
};

TEST_F(SynthCli, WritesACornellFolderThatEveryCommandReads) {
  TempDir tmp;
  const fs::path out = tmp.path() / "synth";
  const RunResult r = RunGraspkit("synth --n 1 --seed 6 --max-objects 2 --grasps-per-object 2 --out " +
                                  Quote(out) + " --json");
  if (r.code != 0 && r.err.find("EGL") != std::string::npos) GTEST_SKIP() << "no headless EGL/OpenGL here";
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = r.json();
  EXPECT_EQ(j["scenes"], 1);
  EXPECT_EQ(j["first"], "pcd2000");
  EXPECT_EQ(j["seed"], 6);
  const int positive = j["positive"].get<int>();
  ASSERT_GT(positive, 0);
  EXPECT_THAT(r.err, HasSubstr("1/1 scenes"));  // the progress line
  for (const char* f :
       {"r.png", "d.tiff", "cpos.txt", "cneg.txt", "mask.png", "boxes.json", "camera.json", "X_BC.json"}) {
    EXPECT_TRUE(fs::is_regular_file(out / (std::string("pcd2000") + f))) << f;
  }

  const RunResult stats = RunGraspkit("dataset stats " + Quote(out) + " --json");
  ASSERT_EQ(stats.code, 0) << stats.err;
  EXPECT_EQ(stats.json()["images"], 1);
  EXPECT_EQ(stats.json()["with_depth"], 1);
  EXPECT_EQ(stats.json()["positive"], positive);
  EXPECT_EQ(stats.json()["negative"], j["negative"]);

  const fs::path pred = tmp.path() / "pred.json";
  ASSERT_EQ(RunGraspkit("dataset to-pred " + Quote(out) + " -o " + Quote(pred)).code, 0);
  const RunResult score = RunGraspkit("score --pred " + Quote(pred) + " --data " + Quote(out) + " --json");
  ASSERT_EQ(score.code, 0) << score.err;
  for (const auto& [threshold, accuracy] : score.json()["accuracy"].items())
    EXPECT_EQ(accuracy, 1.0) << threshold;
}

TEST_F(SynthCli, BadInputIsOneLineAndWritesNothing) {
  TempDir tmp;
  const std::string out = " --out " + Quote(tmp.path() / "new");
  auto expect_error = [&](const std::string& args, int code, const std::string& needle) {
    SCOPED_TRACE(args);
    ExpectOneLineError(RunGraspkit("synth --n 1" + out + " " + args), code, needle);
    EXPECT_FALSE(fs::exists(tmp.path() / "new"));
  };
  const RunResult unknown = RunGraspkit("synth --n 1" + out + " --objects banana,spoon");
  ExpectOneLineError(unknown, 2, "unknown object 'spoon'");
  EXPECT_THAT(unknown.err, HasSubstr("glue_stick"));  // and the valid ones
  expect_error("--max-objects 0", 2, "--max-objects");
  expect_error("--objects hammer --max-objects 3", 2, "--max-objects 3: at most 1 object of 'hammer' fits");
  expect_error("--max-objects 40", 2, "fit on the platform");
  expect_error("--assets /tmp --objects banana,mouse", 2,
               "--objects: mouse has no YCB model (those with one: screwdriver, banana,");
  expect_error("--assets /tmp --objects table2", 2, "has no YCB model");
  expect_error("--assets " + Quote(tmp.path() / "none"), 1, "--assets: no such folder");
  expect_error("--jobs 0", 2, "--jobs");
  expect_error("--shard 3/2", 2, "--shard: expected K/N with 1 <= K <= N, got '3/2'");
  expect_error("--shard 0/2", 2, "--shard");
  expect_error("--shard two", 2, "--shard: expected K/N");
  expect_error("--shard 1/2", 2, "--shard: shard 1/2: more shards than the 1 scenes");
  expect_error("--object-set " + Quote(tmp.path()), 2, "--object-set requires --assets");
  expect_error("--object-list x.txt", 2, "--object-list requires --object-set");
  ExpectOneLineError(RunGraspkit("synth --n 0" + out), 2, "--n");
  EXPECT_FALSE(fs::exists(tmp.path() / "new"));

  // An existing folder with something in it, or a file: refused, and left as it was.
  const fs::path full = tmp.path() / "full";
  fs::create_directories(full);
  std::ofstream(full / "pcd2000r.png") << "mine";
  ExpectOneLineError(RunGraspkit("synth --n 1 --out " + Quote(full)), 1, "not empty");
  EXPECT_EQ(std::distance(fs::directory_iterator(full), fs::directory_iterator()), 1);
  std::ifstream kept(full / "pcd2000r.png");
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(kept), {}), "mine");
  ExpectOneLineError(RunGraspkit("synth --n 1 --out " + Quote(full / "pcd2000r.png")), 1, "not a folder");
}

// Slurm job arrays: shards 1/2 and 2/2 together are the unsharded run, byte for byte.
TEST_F(SynthCli, ShardsTogetherAreTheWholeSetByteForByte) {
  TempDir tmp;
  const std::string args = "synth --n 3 --seed 4 --max-objects 1 --grasps-per-object 1 -q --out ";
  const RunResult whole = RunGraspkit(args + Quote(tmp.path() / "whole"));
  if (whole.code != 0 && whole.err.find("EGL") != std::string::npos) GTEST_SKIP() << "no headless EGL/OpenGL here";
  ASSERT_EQ(whole.code, 0) << whole.err;
  for (const char* k : {"1", "2"}) {
    const RunResult r = RunGraspkit(args + Quote(tmp.path() / (std::string("shard") + k)) + " --shard " + k + "/2 --json");
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(r.json()["shard"], std::string(k) + "/2");
  }
  auto bytes = [](const fs::path& f) {
    std::ifstream in(f, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  std::map<std::string, std::string> sharded;
  for (const char* d : {"shard1", "shard2"}) {
    for (const auto& e : fs::directory_iterator(tmp.path() / d)) {
      EXPECT_TRUE(sharded.emplace(e.path().filename().string(), bytes(e.path())).second) << "in both: " << e.path();
    }
  }
  std::map<std::string, std::string> unsharded;
  for (const auto& e : fs::directory_iterator(tmp.path() / "whole")) unsharded[e.path().filename().string()] = bytes(e.path());
  EXPECT_EQ(sharded.size(), unsharded.size());
  EXPECT_TRUE(sharded == unsharded);
  EXPECT_TRUE(sharded.count("pcd2000r.png") && sharded.count("pcd2002r.png"));
}

}  // namespace
}  // namespace graspkit::test
