// graspkit sim clutter: the clutter-removal benchmark's command line, its JSON and its errors.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "cli/cli_util.h"
#include "test_util.h"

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

// Scanned objects from a folder (issue 28): skipped ones named on stderr and in the JSON, the
// intervals and the failure list beside today's keys, and a contact sheet.
TEST_F(ClutterCli, AnObjectSetRunsInTheHighFidelityCell) {
  const std::filesystem::path assets = std::filesystem::path(GRASPKIT_SHARED_DIR) / "assets" / "mujoco";
  if (!std::filesystem::is_directory(assets / "gso") || !std::filesystem::is_directory(assets / "menagerie"))
    GTEST_SKIP() << "no GSO assets at " << assets;
  TempDir tmp;
  const std::string list = (tmp.path() / "list.txt").string();
  std::ofstream(list) << "Beta_Glucan\nThreshold_Ramekin_White_Porcelain\nNo_Such_Object\n";
  const std::string a = Quote(assets.string());
  const RunResult r = RunGraspkit("sim clutter --assets " + a + " --object-set " + Quote((assets / "gso").string()) +
                                  " --object-list " + Quote(list) + " --variants oracle --objects-per-scene 1 --rounds 1" +
                                  " --depth-noise --failures " + Quote(tmp.path() / "f.png") + " --json");
  if (r.code != 0 && r.err.find("EGL") != std::string::npos) GTEST_SKIP() << "no EGL here: " << r.err;
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("skipped object Threshold_Ramekin_White_Porcelain: 110 mm across"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("skipped object No_Such_Object: not in the set"), std::string::npos) << r.err;
  const nlohmann::json j = r.json();
  ASSERT_EQ(j["skipped"].size(), 2u);
  EXPECT_EQ(j["per_round"][0]["objects"][0], "beta_glucan");
  const nlohmann::json& v = j["variants"]["oracle"];
  for (const char* key : {"success_rate", "percent_cleared", "success_rate_ci95", "percent_cleared_ci95", "failures"})
    EXPECT_TRUE(v.contains(key)) << key;
  EXPECT_LE(v["success_rate_ci95"][0].get<double>(), v["success_rate"].get<double>());
  EXPECT_TRUE(std::filesystem::exists(tmp.path() / "f.png"));
  ExpectOneLineError(RunGraspkit("sim clutter --assets " + a + " --object-set " + Quote(tmp.path() / "none")), 1,
                     "no such object set folder");
  ExpectOneLineError(RunGraspkit("sim clutter --object-set " + Quote(tmp.path())), 2, "--object-set requires --assets");
}

// The jaw check is the lab's (issue 28): its JSON says it was on; the product has no such flag.
TEST_F(ClutterCli, TheLabsJawCheckRunsAndTheProductRefusesIt) {
  const RunResult r = RunLab(
      "sim clutter --variants oracle --objects glasses_case,mouse --objects-per-scene 2 --rounds 1 --seed 4 "
      "--jaw-check --json");
  if (r.code != 0 && r.err.find("EGL") != std::string::npos) GTEST_SKIP() << "no EGL here: " << r.err;
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = r.json();
  EXPECT_EQ(j.value("jaw_check", false), true);
  EXPECT_EQ(j["per_round"].size(), 1u);
  ExpectOneLineError(RunGraspkit("sim clutter --jaw-check"), 2, "--jaw-check");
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
