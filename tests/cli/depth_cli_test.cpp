// Real rigs on the command line: 16-bit millimetre PNG depth with --depth-scale, the checks on a
// depth image (all holes, mostly holes, a scale that is off), and lens distortion in camera.json.
#include <cmath>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "cli/cli_util.h"
#include "graspkit/core/camera.h"
#include "test_util.h"

namespace graspkit::test {
namespace {
namespace fs = std::filesystem;
using ::testing::HasSubstr;

// The demo's scene (r.png, d.tiff in metres, camera.json, X_BC.json) and the same depth as a
// 16-bit PNG in millimetres (NaN → 0, the drivers' "no reading").
class DepthCli : public ::testing::Test {
 protected:
  void SetUp() override {
    const RunResult r = RunGraspkit("demo --reference -o " + Quote(tmp_.path()));
    ASSERT_EQ(r.code, 0) << r.err;
    const RunResult j = RunGraspkit("demo --reference --json");
    ASSERT_EQ(j.code, 0) << j.err;
    const nlohmann::json demo = j.json();
    const nlohmann::json& g = demo.at("grasp");
    grasp_row_ = static_cast<int>(std::lround(g["y"].get<double>()));
    grasp_ = std::to_string(g["x"].get<double>()) + " " + std::to_string(g["y"].get<double>()) + " " +
             std::to_string(g["w"].get<double>()) + " " + std::to_string(g["h"].get<double>()) + " " +
             std::to_string(g["theta_deg"].get<double>());
    metres_ = cv::imread((tmp_.path() / "d.tiff").string(), cv::IMREAD_UNCHANGED);
    ASSERT_EQ(metres_.type(), CV_32FC1);
    ASSERT_TRUE(cv::imwrite(Png("d_mm.png").string(), Millimetres(metres_)));
  }
  static cv::Mat Millimetres(const cv::Mat& metres) {
    cv::Mat mm(metres.size(), CV_16UC1);
    for (int r = 0; r < metres.rows; ++r) {
      for (int c = 0; c < metres.cols; ++c) {
        const float z = metres.at<float>(r, c);
        mm.at<uint16_t>(r, c) = std::isfinite(z) && z > 0 ? static_cast<uint16_t>(std::lround(z * 1000)) : 0;
      }
    }
    return mm;
  }
  fs::path Png(const std::string& name) const { return tmp_.path() / name; }
  std::string Pose(const fs::path& depth, const std::string& extra = "") const {
    return "pose --json --grasp " + Quote(grasp_) + " --depth " + Quote(depth) + " --camera " +
           Quote(tmp_.path() / "camera.json") + " --hand-eye " + Quote(tmp_.path() / "X_BC.json") + extra;
  }
  TempDir tmp_;
  std::string grasp_;
  int grasp_row_ = 0;
  cv::Mat metres_;
};

TEST_F(DepthCli, MillimetrePngGivesTheTiffsPose) {
  const RunResult tiff = RunGraspkit(Pose(tmp_.path() / "d.tiff"));
  ASSERT_EQ(tiff.code, 0) << tiff.err;
  EXPECT_EQ(tiff.err, "");
  const RunResult png = RunGraspkit(Pose(Png("d_mm.png"), " --depth-scale 0.001"));
  ASSERT_EQ(png.code, 0) << png.err;
  EXPECT_EQ(png.err, "");
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(png.json()["p_BG_m"][i].get<double>(), tiff.json()["p_BG_m"][i].get<double>(), 1.5e-3) << i;
  }
  EXPECT_NEAR(png.json()["depth_m"].get<double>(), tiff.json()["depth_m"].get<double>(), 1e-3);
  // A float TIFF in millimetres with the scale is the same too.
  ASSERT_TRUE(cv::imwrite((tmp_.path() / "d_mm.tiff").string(), metres_ * 1000.0));
  const RunResult float_mm = RunGraspkit(Pose(tmp_.path() / "d_mm.tiff", " --depth-scale 0.001"));
  ASSERT_EQ(float_mm.code, 0) << float_mm.err;
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(float_mm.json()["p_BG_m"][i].get<double>(), tiff.json()["p_BG_m"][i].get<double>(), 1e-6) << i;
  }
}

TEST_F(DepthCli, SixteenBitWithoutAScaleSaysWhatToGive) {
  ExpectOneLineError(RunGraspkit(Pose(Png("d_mm.png"))), 1,
                     "d_mm.png: 16-bit depth needs --depth-scale (metres per unit, e.g. 0.001 for millimetres)");
  for (const char* bad : {"0", "-0.001", "nan", "abc"}) {
    ExpectOneLineError(RunGraspkit(Pose(Png("d_mm.png"), std::string(" --depth-scale ") + bad)), 2, "--depth-scale");
  }
  // A 3-channel 16-bit image is no depth image.
  ASSERT_TRUE(cv::imwrite(Png("rgb16.png").string(), cv::Mat(480, 640, CV_16UC3, cv::Scalar(700, 700, 700))));
  ExpectOneLineError(RunGraspkit(Pose(Png("rgb16.png"), " --depth-scale 0.001")), 1, "3 channel(s) of 16-bit");
}

TEST_F(DepthCli, AllHolesIsAnError) {
  ASSERT_TRUE(cv::imwrite(Png("zero.png").string(), cv::Mat(480, 640, CV_16UC1, cv::Scalar(0))));
  ExpectOneLineError(RunGraspkit(Pose(Png("zero.png"), " --depth-scale 0.001")), 1,
                     "zero.png: no valid depth (all 307200 pixels are 0, negative or not finite)");
}

TEST_F(DepthCli, MostlyHolesWarnsAndRuns) {
  // Keep a band through the grasp centre, blank the rest: 90 % holes.
  cv::Mat mm = Millimetres(metres_);
  const int keep_from = grasp_row_ - 24, keep_to = grasp_row_ + 24;
  mm.rowRange(0, keep_from).setTo(0);
  mm.rowRange(keep_to, 480).setTo(0);
  ASSERT_TRUE(cv::imwrite(Png("holes.png").string(), mm));
  const RunResult r = RunGraspkit(Pose(Png("holes.png"), " --depth-scale 0.001"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err.rfind("graspkit: warning: ", 0), 0u) << r.err;
  EXPECT_THAT(r.err, HasSubstr("holes.png: 90% of the 307200 depth pixels are 0, negative or not finite"));
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_GT(r.json()["depth_m"].get<double>(), 0.1);
}

TEST_F(DepthCli, AWrongScaleNamesTheMedian) {
  // Millimetres taken for metres: the box and table lie hundreds of "metres" away.
  const RunResult r = RunGraspkit(Pose(Png("d_mm.png"), " --depth-scale 1"));
  ExpectOneLineError(r, 1, "d_mm.png: median depth ");
  EXPECT_THAT(r.err, HasSubstr(" m at depth scale 1 (metres per unit): is --depth-scale right? 0.001 would make it"));
  // Float metres scaled as if millimetres: millimetres of depth.
  ExpectOneLineError(RunGraspkit(Pose(tmp_.path() / "d.tiff", " --depth-scale 0.001")), 1,
                     "at depth scale 0.001 (metres per unit): is --depth-scale right? 1 would make it");
}

TEST_F(DepthCli, DetectTakesTheScaleToo) {
  // Without the nets layer `detect --help` still succeeds, and says so.
  if (RunGraspkit("detect --help").out.find("not built") != std::string::npos) {
    GTEST_SKIP() << "built without the detector";
  }
  const std::string rgb = Quote(tmp_.path() / "r.png");
  const std::string cam = " --camera " + Quote(tmp_.path() / "camera.json") + " --hand-eye " +
                          Quote(tmp_.path() / "X_BC.json");
  EXPECT_THAT(RunGraspkit("detect --help").out, HasSubstr("--depth-scale"));
  ExpectOneLineError(RunGraspkit("detect " + rgb + " --depth-scale 0.001"), 2, "--depth-scale");
  // The depth is read (and refused) before the model is loaded.
  ExpectOneLineError(RunGraspkit("detect " + rgb + " --depth " + Quote(Png("d_mm.png")) + cam), 1,
                     "16-bit depth needs --depth-scale");
  ExpectOneLineError(RunGraspkit("detect " + rgb + " --depth " + Quote(Png("d_mm.png")) + cam + " --depth-scale 1"),
                     1, "is --depth-scale right?");
}

// camera.json's distortion reaches the pose: the point is X_BC · Deproject(K with distortion).
TEST_F(DepthCli, PoseUndistortsWithTheCamerasDistortion) {
  const RunResult plain = RunGraspkit(Pose(tmp_.path() / "d.tiff"));
  ASSERT_EQ(plain.code, 0) << plain.err;
  auto camera = nlohmann::json::parse(std::ifstream(tmp_.path() / "camera.json"));
  camera["distortion"] = {-0.28, 0.09, 0.0012, -0.0008, -0.012};
  std::ofstream(tmp_.path() / "camera.json") << camera.dump();
  const RunResult lens = RunGraspkit(Pose(tmp_.path() / "d.tiff"));
  ASSERT_EQ(lens.code, 0) << lens.err;
  const auto j = lens.json();
  CameraIntrinsics K{camera["fx"].get<double>(), camera["fy"].get<double>(), camera["cx"].get<double>(),
                     camera["cy"].get<double>(), camera["width"].get<int>(), camera["height"].get<int>(),
                     camera["distortion"].get<std::vector<double>>()};
  const auto& g = j["grasp"];
  const Eigen::Vector3d p_CG = Deproject(K, g["x"].get<double>(), g["y"].get<double>(), j["depth_m"].get<double>());
  const auto rows = nlohmann::json::parse(std::ifstream(tmp_.path() / "X_BC.json"))["X_BC"];
  for (int i = 0; i < 3; ++i) {
    const double expected = rows[i][0].get<double>() * p_CG.x() + rows[i][1].get<double>() * p_CG.y() +
                            rows[i][2].get<double>() * p_CG.z() + rows[i][3].get<double>();
    EXPECT_NEAR(j["p_BG_m"][i].get<double>(), expected, 1e-9) << i;
  }
  // The camera's distortion array is checked strictly.
  camera["distortion"] = {0.1, 0.2};
  std::ofstream(tmp_.path() / "camera.json") << camera.dump();
  ExpectOneLineError(RunGraspkit(Pose(tmp_.path() / "d.tiff")), 1, "\"distortion\" must hold 4, 5 or 8 numbers");
}

// A lens model that inverts in the middle of the image but folds over at its corners (a k3 fitted
// to views that never reached them) is read; a grasp at a corner is refused when it is
// deprojected, one line naming the pixel, exit 1 (a fact about the camera file).
TEST_F(DepthCli, AGraspWhereTheLensModelFoldsOverIsADataError) {
  auto camera = nlohmann::json::parse(std::ifstream(tmp_.path() / "camera.json"));
  camera["distortion"] = {-0.135, 0.571, 0.0009, -0.0005, -4.19};
  std::ofstream(tmp_.path() / "camera.json") << camera.dump();
  ASSERT_EQ(RunGraspkit(Pose(tmp_.path() / "d.tiff")).code, 0);  // the demo's grasp, near the centre
  const std::string corner = "pose --grasp \"2 2 20 10 0\" --depth " + Quote(tmp_.path() / "d.tiff") +
                             " --camera " + Quote(tmp_.path() / "camera.json") + " --hand-eye " +
                             Quote(tmp_.path() / "X_BC.json");
  ExpectOneLineError(RunGraspkit(corner), 1, "cannot undistort pixel");
}

}  // namespace
}  // namespace graspkit::test
