// graspkit sim clutter: the clutter-removal benchmark's command line, its JSON and its errors.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cli/cli_util.h"

namespace graspkit::test {
namespace {

class ClutterCli : public ::testing::Test {
 protected:
  void SetUp() override {
    const RunResult help = RunGraspkit("sim --help");
    if (help.out.find("clutter") == std::string::npos) GTEST_SKIP() << "graspkit was built without the sim layer";
  }
};

TEST_F(ClutterCli, OracleJsonHasTheSummaryKeys) {
  const RunResult r = RunGraspkit(
      "sim clutter --variants oracle --objects glasses_case,mouse --objects-per-scene 2 --rounds 1 --seed 4 --json");
  if (r.code != 0 && r.err.find("EGL") != std::string::npos) GTEST_SKIP() << "no EGL here: " << r.err;
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = r.json();
  EXPECT_EQ(j["scenes"], "packed");
  EXPECT_EQ(j["rounds"], 1);
  EXPECT_EQ(j["objects_per_scene"], 2);
  EXPECT_EQ(j["seed"], 4);
  ASSERT_TRUE(j["variants"].contains("oracle"));
  for (const char* key : {"grasps", "success_rate", "percent_cleared", "ms_per_grasp"})
    EXPECT_TRUE(j["variants"]["oracle"].contains(key)) << key;
  ASSERT_EQ(j["per_round"].size(), 1u);
  EXPECT_EQ(j["per_round"][0]["stop"], "cleared");
}

TEST_F(ClutterCli, BadValuesAreOneLineErrors) {
  ExpectOneLineError(RunGraspkit("sim clutter --scenes heap"), 2, "'heap'");
  ExpectOneLineError(RunGraspkit("sim clutter --objects-per-scene 0"), 2, "got 0");
  ExpectOneLineError(RunGraspkit("sim clutter --objects-per-scene 12"), 2, "objects per scene 12");
  ExpectOneLineError(RunGraspkit("sim clutter --objects mouse,hamer"), 2, "'hamer'");
  ExpectOneLineError(RunGraspkit("sim clutter --variants oracle,best"), 2, "'best'");
  ExpectOneLineError(RunGraspkit("sim clutter --rounds 0"), 2, "--rounds");
  // The model is checked before any round runs.
  const RunResult missing = RunGraspkit("sim clutter --model /nonexistent/model.pt --rounds 1");
  if (missing.code == 2) {
    ExpectOneLineError(missing, 2, "built without the detector");
  } else {
    ExpectOneLineError(missing, 1, "/nonexistent/model.pt");
  }
}

}  // namespace
}  // namespace graspkit::test
