// The real-rig steps of docs/calibration.md, run on the simulator's views: `sim calibration-views`
// → `calibrate intrinsics` → `calibrate hand-eye` → `pose`, checked against the simulator's truth.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <fstream>

#include "cli/cli_util.h"
#include "test_util.h"

namespace graspkit::test {
namespace {
namespace fs = std::filesystem;
using ::testing::HasSubstr;

nlohmann::json ReadJson(const fs::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

Eigen::Isometry3d TransformOf(const nlohmann::json& rows) {
  Eigen::Matrix4d M;
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) M(r, c) = rows.at(r).at(c).get<double>();
  }
  return Eigen::Isometry3d(M);
}

class CalibrationSimCli : public ::testing::Test {
 protected:
  void SetUp() override {
    if (RunGraspkit("sim --help").out.find("calibration-views") == std::string::npos) {
      GTEST_SKIP() << "graspkit was built without the sim layer";
    }
  }
};

TEST_F(CalibrationSimCli, TheSimulatedRigCalibratesBackToItsTruth) {
  TempDir tmp;
  const fs::path views = tmp.path() / "views";
  const RunResult r = RunGraspkit("sim calibration-views --n 8 --seed 5 -q -o " + Quote(views));
  if (r.code != 0 && r.err.find("EGL") != std::string::npos) GTEST_SKIP() << "no EGL here: " << r.err;
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"view_000.png", "view_007.png", "poses.json", "board.json", "truth/camera.json",
                        "truth/X_BC.json", "truth/X_FM.json"}) {
    EXPECT_TRUE(fs::exists(views / f)) << f;
  }
  EXPECT_FALSE(fs::exists(views / "view_008.png"));
  EXPECT_EQ(ReadJson(views / "poses.json")["views"].size(), 8u);

  const fs::path camera = tmp.path() / "camera.json";
  const RunResult intr = RunGraspkit("calibrate intrinsics --images " + Quote(views) + " --board-file " +
                                     Quote(views / "board.json") + " -o " + Quote(camera) + " --json");
  ASSERT_EQ(intr.code, 0) << intr.err;
  const nlohmann::json K = ReadJson(camera), K_true = ReadJson(views / "truth" / "camera.json");
  EXPECT_NEAR(K["fx"].get<double>(), K_true["fx"].get<double>(), 0.005 * K_true["fx"].get<double>());
  EXPECT_NEAR(K["fy"].get<double>(), K_true["fy"].get<double>(), 0.005 * K_true["fy"].get<double>());
  EXPECT_EQ(K["width"], 640);

  const fs::path X_BC = tmp.path() / "X_BC.json";
  const RunResult he = RunGraspkit("calibrate hand-eye --images " + Quote(views) + " --robot-poses " +
                                   Quote(views / "poses.json") + " --board-file " + Quote(views / "board.json") +
                                   " --camera " + Quote(camera) + " -o " + Quote(X_BC) + " --json");
  ASSERT_EQ(he.code, 0) << he.err;
  const Eigen::Isometry3d got = TransformOf(ReadJson(X_BC)["X_BC"]);
  const Eigen::Isometry3d truth = TransformOf(ReadJson(views / "truth" / "X_BC.json")["X_BC"]);
  EXPECT_LT(1000 * (got.translation() - truth.translation()).norm(), 2.0);
  EXPECT_LT(Eigen::AngleAxisd(got.linear().transpose() * truth.linear()).angle() * 180 / M_PI, 0.2);
}

TEST_F(CalibrationSimCli, BadOptionsAreOneLine) {
  TempDir tmp;
  ExpectOneLineError(RunGraspkit("sim calibration-views --n 0 -o " + Quote(tmp.path() / "v")), 2, "--n");
  ExpectOneLineError(RunGraspkit("sim calibration-views --setup sideways -o " + Quote(tmp.path() / "v")), 2,
                     "sideways");
  ExpectOneLineError(RunGraspkit("sim calibration-views --max-tilt 80 -o " + Quote(tmp.path() / "v")), 2,
                     "--max-tilt");
  std::ofstream(tmp.path() / "file") << "x";
  ExpectOneLineError(RunGraspkit("sim calibration-views --n 1 -o " + Quote(tmp.path() / "file")), 1, "file");
  EXPECT_FALSE(fs::exists(tmp.path() / "v"));
}

}  // namespace
}  // namespace graspkit::test
