// graspkit sim: the commands run, print what they promise, and fail with one clear line.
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

// Skips when this build has no MuJoCo layer (GRASPKIT_WITH_SIM=OFF or MuJoCo/EGL missing).
class SimCli : public ::testing::Test {
 protected:
  void SetUp() override {
    const RunResult help = RunGraspkit("--help");
    if (help.out.find("not in this build") != std::string::npos)
      GTEST_SKIP() << "graspkit was built without the sim layer";
  }
};

TEST_F(SimCli, TorqueJsonHasOneRunPerAngle) {
  const RunResult r = RunGraspkit("sim torque --object wrench --angle-error 0,10 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = r.json();
  EXPECT_EQ(j["object"], "wrench");
  ASSERT_EQ(j["runs"].size(), 2u);
  EXPECT_LT(3 * j["runs"][0]["peak_abs_mz_nm"].get<double>(), j["runs"][1]["peak_abs_mz_nm"].get<double>());
  EXPECT_EQ(j["runs"][0]["outcome"], "success");
  EXPECT_EQ(j["runs"][0]["message"], "");
}

// gnuplot's messages must not reach stdout: with --plot, --json still prints JSON only.
TEST_F(SimCli, TorquePlotKeepsTheJsonClean) {
  TempDir tmp;
  const fs::path png = tmp.path() / "mz.png";
  const RunResult r =
      RunGraspkit("sim torque --object hammer --angle-error 0,10 --plot " + Quote(png) + " --json");
  if (r.code != 0 && r.err.find("gnuplot is not installed") != std::string::npos) {
    ExpectOneLineError(r, 1, "gnuplot is not installed");
    GTEST_SKIP() << "no gnuplot here";
  }
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_NO_THROW(r.json()) << r.out;
  EXPECT_EQ(r.json()["runs"].size(), 2u);
  EXPECT_GT(fs::file_size(png), 1000u);
  // A plot that cannot be written: one error line, and stdout holds no half-printed JSON.
  const RunResult bad = RunGraspkit("sim torque --object hammer --angle-error 0 --plot " +
                                    Quote(tmp.path() / "no" / "mz.png") + " --json");
  ExpectOneLineError(bad, 1, "mz.png");
  EXPECT_EQ(bad.out, "");
}

TEST_F(SimCli, TrialsOracle) {
  const RunResult r = RunGraspkit("sim trials --objects mouse --placements 2 --seed 3 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = r.json();
  EXPECT_EQ(j["per_object"]["mouse"]["trials"], 2);
  EXPECT_TRUE(j.contains("success_rate"));
  EXPECT_GT(j["realtime_factor"].get<double>(), 0.0);
  EXPECT_GT(j["physics_steps"].get<long>(), 0);
  EXPECT_GT(j["step_wall_s"].get<double>(), 0.0);
  EXPECT_EQ(j["scenes_built"], 2);
  EXPECT_GT(j["scene_build_wall_s"].get<double>(), 0.0);
}

TEST_F(SimCli, RenderWritesAnImage) {
  TempDir tmp;
  const RunResult r = RunGraspkit("sim render --object banana -o " + Quote(tmp.path() / "b.png") +
                                  " --frames " + Quote(tmp.path() / "frames"));
  if (r.code != 0 && r.err.find("EGL") != std::string::npos) GTEST_SKIP() << "no EGL here: " << r.err;
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(tmp.path() / "b.png"));
  EXPECT_TRUE(fs::exists(tmp.path() / "frames" / "d.tiff"));
}

// --background: the same cell without its objects, for detect --background.
TEST_F(SimCli, RenderWritesTheEmptySceneAsBackground) {
  TempDir tmp;
  const RunResult r = RunGraspkit("sim render --object banana -o " + Quote(tmp.path() / "b.png") + " --background " +
                                  Quote(tmp.path() / "empty.png"));
  if (r.code != 0 && r.err.find("EGL") != std::string::npos) GTEST_SKIP() << "no EGL here: " << r.err;
  ASSERT_EQ(r.code, 0) << r.err;
  const cv::Mat scene = cv::imread((tmp.path() / "b.png").string()), empty = cv::imread((tmp.path() / "empty.png").string());
  ASSERT_EQ(scene.size(), empty.size());
  cv::Mat diff, moved;
  cv::absdiff(scene, empty, diff);
  cv::cvtColor(diff, diff, cv::COLOR_BGR2GRAY);
  cv::threshold(diff, moved, 30, 255, cv::THRESH_BINARY);
  const double changed = static_cast<double>(cv::countNonZero(moved)) / moved.total();
  EXPECT_GT(changed, 0.001);  // the banana is gone
  EXPECT_LT(changed, 0.2);    // and nothing else moved
  ExpectOneLineError(RunGraspkit("sim render --object banana -o " + Quote(tmp.path() / "c.png") + " --background " +
                                 Quote(tmp.path() / "empty.txt")),
                     2, "--background");
  EXPECT_FALSE(fs::exists(tmp.path() / "c.png"));
}

// Every output is checked before any is written: a bad --frames used to fail after -o was written.
TEST_F(SimCli, RenderChecksEveryOutputBeforeWriting) {
  TempDir tmp;
  const fs::path png = tmp.path() / "b.png", file = tmp.path() / "not-a-dir";
  std::ofstream(file) << "x";
  ExpectOneLineError(RunGraspkit("sim render --object banana -o " + Quote(png) + " --frames " + Quote(file)), 1,
                     "--frames: " + file.string() + " exists and is not a folder");
  EXPECT_FALSE(fs::exists(png));
  ExpectOneLineError(RunGraspkit("sim render --object banana -o " + Quote(png) + " --trial-frames " +
                                 Quote(file / "sub")),
                     1, "--trial-frames: cannot create the folder");
  EXPECT_FALSE(fs::exists(png));
  ExpectOneLineError(RunGraspkit("sim render --object banana -o " + Quote(tmp.path() / "b.txt") + " --frames " +
                                 Quote(tmp.path() / "frames")),
                     2, "b.txt is not an image file name");
  ExpectOneLineError(RunGraspkit("sim render --object banana -o " + Quote(tmp.path() / "nodir" / "b.png")), 1,
                     "folder " + (tmp.path() / "nodir").string() + " does not exist");
  // A bad object is found before any folder is made.
  ExpectOneLineError(RunGraspkit("sim render --object hamer -o " + Quote(png) + " --frames " +
                                 Quote(tmp.path() / "frames")),
                     2, "hamer");
  EXPECT_FALSE(fs::exists(tmp.path() / "frames"));
}

TEST_F(SimCli, RenderJsonReportsTheFrameTime) {
  TempDir tmp;
  const RunResult r = RunGraspkit("sim render --object mouse -o " + Quote(tmp.path() / "m.png") + " --json");
  if (r.code != 0 && r.err.find("EGL") != std::string::npos) GTEST_SKIP() << "no EGL here: " << r.err;
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_GT(r.json()["render_wall_s"].get<double>(), 0.0);
}

TEST_F(SimCli, Errors) {
  ExpectOneLineError(RunGraspkit("sim render --object hamer -o /tmp/x.png"), 2, "unknown object 'hamer'");
  ExpectOneLineError(RunGraspkit("sim torque --object banana --angle-error 0,abc"), 2, "--angle-error");
  ExpectOneLineError(RunGraspkit("sim trials --objects mouse --assets /nonexistent/assets"), 1,
                     "/nonexistent/assets");
  ExpectOneLineError(RunGraspkit("sim trials --objects nothing"), 2, "nothing");
  ExpectOneLineError(RunGraspkit("sim trials --pick score"), 2, "--detector");
  ExpectOneLineError(RunGraspkit("sim trials --detector some.pt --pick nearest"), 2, "nearest");
  // The command line is checked before the model loads.
  ExpectOneLineError(RunGraspkit("sim trials --objects nothing --detector some.pt"), 2, "nothing");
  const RunResult missing = RunGraspkit("sim trials --detector some.pt");
  if (missing.code == 2) {
    ExpectOneLineError(missing, 2, "built without the detector");
  } else {
    ExpectOneLineError(missing, 1, "some.pt");
  }
}

// Issue 12's multi-object frame: the paper's four objects side by side on a 4-wide grid, 12 cm
// apart, each lying along y; `detect --objects depth` (what stands above the platform) gives
// exactly four objects, each with a grasp. (The shipped model's own mask joins two of them:
// docs/stage2.md.)
TEST_F(SimCli, FourObjectsSideBySideAreFourObjectsFromDepth) {
  TempDir tmp;
  const fs::path frames = tmp.path() / "four";
  const RunResult r = RunGraspkit("sim render --object screwdriver,banana,hammer,wrench --columns 4 --spacing \"0.12 0.12\""
                                  " --yaw 90 --y -0.12 -o " + Quote(tmp.path() / "four.png") + " --frames " + Quote(frames));
  if (r.code != 0 && r.err.find("EGL") != std::string::npos) GTEST_SKIP() << "no EGL here: " << r.err;
  ASSERT_EQ(r.code, 0) << r.err;
  const auto in = [&](const char* name) { return Quote(frames / name); };
  const RunResult d = RunGraspkit("detect " + in("r.png") + " --depth " + in("d.tiff") + " --camera " + in("camera.json") +
                                  " --hand-eye " + in("X_BC.json") + " --robot ur5 --objects depth --threads 1 --json");
  if (d.code == 2 && d.err.find("not built") != std::string::npos) GTEST_SKIP() << d.err;
  ASSERT_EQ(d.code, 0) << d.err;
  const nlohmann::json j = d.json();
  EXPECT_EQ(j["object_source"], "depth");
  ASSERT_EQ(j["objects"].size(), 4u) << j["objects"].dump();
  for (const nlohmann::json& o : j["objects"]) EXPECT_TRUE(o["grasp"].is_object()) << o.dump();
  // A bad pitch is a usage error naming it.
  ExpectOneLineError(RunGraspkit("sim render --object banana,hammer --spacing \"0.1\" -o " + Quote(tmp.path() / "x.png")),
                     2, "--spacing");
  ExpectOneLineError(RunGraspkit("sim render --object banana,hammer --spacing \"0 0.1\" -o " + Quote(tmp.path() / "x.png")),
                     2, "--spacing");
}

// The shipped detector beside the oracle over the same placements (issue 5, step 5).
TEST_F(SimCli, TrialsWithTheDetectorReportEveryVariant) {
  const RunResult r = RunGraspkit("sim trials --objects glasses_case --placements 1 --detector default --threads 1 --json");
  if (r.code == 2 && r.err.find("built without the detector") != std::string::npos) GTEST_SKIP() << r.err;
  if (r.code != 0 && r.err.find("EGL") != std::string::npos) GTEST_SKIP() << "no EGL here: " << r.err;
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = r.json();
  EXPECT_EQ(j["source"], "detector");
  ASSERT_TRUE(j["variants"].contains("oracle"));
  ASSERT_TRUE(j["variants"].contains("stage1"));
  // The shipped model has the R-CenterNet head: the fused variant too, and it is the headline.
  const bool fused = j["variants"].contains("fused");
  EXPECT_EQ(j["variant"], fused ? "fused" : "stage1");
  EXPECT_EQ(j["variants"]["oracle"]["success_rate"], 1.0);
  EXPECT_EQ(j["success_rate"], j["variants"][j["variant"].get<std::string>()]["success_rate"]);
  EXPECT_TRUE(j["variants"]["oracle"]["torque"].contains("median_peak_abs_mz_nm"));
  for (const char* key : {"success_rate", "median_peak_abs_mz_nm", "median_angle_to_oracle_deg", "trials"}) {
    EXPECT_TRUE(j["variants"]["stage1"].contains(key)) << key;
  }
  EXPECT_EQ(j["variants"]["stage1"]["trials"], 1);
  EXPECT_EQ(j["detector"]["detections"], 1);
  EXPECT_GT(j["detector"]["mean_ms"].get<double>(), 0.0);
  // With stage 2 also "refined" (the fused grasp on the object's mask).
  EXPECT_EQ(j["variants"].contains("refined"), fused);
  ASSERT_EQ(j["trials"].size(), fused ? 4u : 2u);
  EXPECT_EQ(j["trials"][0]["x_m"], j["trials"][1]["x_m"]);
}

}  // namespace
}  // namespace graspkit::test
