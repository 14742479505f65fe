// graspkit calibrate intrinsics | hand-eye on synthetic chessboard views rendered by the test
// (calibration/board_render.h), then the error paths: one line, exit 2 for a bad flag, 1 for data.
#include <fstream>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "calibration/board_render.h"
#include "cli/cli_util.h"
#include "test_util.h"

namespace graspkit::test {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

constexpr const char* kBoard = " --board 9x6 --square-m 0.025";

json CameraJson(const CameraIntrinsics& K) {
  json j = {{"fx", K.fx}, {"fy", K.fy}, {"cx", K.cx}, {"cy", K.cy}, {"width", K.width}, {"height", K.height}};
  if (!K.distortion.empty()) j["distortion"] = K.distortion;
  return j;
}

void WriteJson(const fs::path& path, const json& j) { std::ofstream(path) << j.dump(2); }

json ReadJson(const fs::path& path) {
  std::ifstream in(path);
  return json::parse(in);
}

Eigen::Isometry3d MatrixOf(const json& rows) {
  Eigen::Matrix4d M;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) M(r, c) = rows.at(r).at(c).get<double>();
  Eigen::Isometry3d X;
  X.matrix() = M;
  return X;
}

class CalibrateCli : public ::testing::Test {
 protected:
  fs::path Path(const std::string& name) const { return tmp_.path() / name; }
  std::string Q(const std::string& name) const { return Quote(Path(name)); }

  // `n` views of the board seen by K, as images/view_00k.png; returns the board poses X_CM.
  std::vector<Eigen::Isometry3d> WriteViews(const CameraIntrinsics& K, int n, unsigned seed) {
    fs::create_directories(Path("images"));
    const std::vector<Eigen::Isometry3d> X_CM = VariedBoardPoses(board_, n, seed);
    for (int k = 0; k < n; ++k)
      cv::imwrite(Path("images/" + ViewName(k)).string(), RenderBoard(board_, K, X_CM[k]));
    return X_CM;
  }
  static std::string ViewName(int k) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "view_%03d.png", k);
    return buf;
  }
  std::string Intrinsics(const std::string& flags = kBoard) const {
    return "calibrate intrinsics --images " + Q("images") + flags + " -o " + Q("camera.json");
  }

  TempDir tmp_;
  BoardGeometry board_;
};

TEST_F(CalibrateCli, IntrinsicsFromSyntheticViewsRejectingTheBadOnes) {
  const CameraIntrinsics truth = TestCamera(true);
  WriteViews(truth, 10, 7);
  std::ofstream(Path("images/corrupt.png")) << "not a png";
  cv::imwrite(Path("images/empty_scene.png").string(), cv::Mat(480, 640, CV_8UC1, cv::Scalar(200)));
  cv::imwrite(Path("images/small.png").string(), cv::Mat(240, 320, CV_8UC1, cv::Scalar(200)));
  std::ofstream(Path("images/notes.txt")) << "not an image";
  const RunResult r = RunGraspkit(Intrinsics() + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const json j = r.json();
  const json& K = j.at("camera");
  std::printf("[ measured ] fx %.3f (%.4f %%)  fy %.3f (%.4f %%)  rms %.4f px\n", K.at("fx").get<double>(),
              100 * (K.at("fx").get<double>() - truth.fx) / truth.fx, K.at("fy").get<double>(),
              100 * (K.at("fy").get<double>() - truth.fy) / truth.fy, j.at("rms_px").get<double>());
  EXPECT_NEAR(K.at("fx").get<double>(), truth.fx, 0.005 * truth.fx);
  EXPECT_NEAR(K.at("fy").get<double>(), truth.fy, 0.005 * truth.fy);
  EXPECT_EQ(K.at("width"), 640);
  EXPECT_EQ(j.at("distortion").size(), 5u);
  EXPECT_EQ(j.at("images"), 13);
  EXPECT_EQ(j.at("views").size(), 10u);
  EXPECT_LT(j.at("rms_px").get<double>(), 0.2);
  const json& rejected = j.at("rejected");
  ASSERT_EQ(rejected.size(), 3u) << rejected.dump();
  EXPECT_EQ(rejected[0].at("image"), "corrupt.png");
  EXPECT_EQ(rejected[1].at("image"), "empty_scene.png");
  EXPECT_EQ(rejected[1].at("reason"), "chessboard of 9x6 inner corners not found");
  EXPECT_EQ(rejected[2].at("reason"), "image is 320x240, expected 640x480");
  const json written = ReadJson(Path("camera.json"));
  EXPECT_EQ(written.at("fx"), K.at("fx"));
  // The same from a board file, as text.
  WriteJson(Path("board.json"), {{"cols", 9}, {"rows", 6}, {"square_m", 0.025}});
  const RunResult text = RunGraspkit(Intrinsics(" --board-file " + Q("board.json")) + " --distortion 4");
  ASSERT_EQ(text.code, 0) << text.err;
  for (const char* needle :
       {"intrinsics from 10 of 13 images", "rejected             corrupt.png: ", "RMS reprojection", "fx fy",
        "distortion           k1 ", "view_009.png", "wrote "}) {
    EXPECT_NE(text.out.find(needle), std::string::npos) << needle << " in:\n" << text.out;
  }
  EXPECT_EQ(ReadJson(Path("camera.json")).at("distortion").size(), 4u);
}

TEST_F(CalibrateCli, ASymmetricBoardIsCalibratedWithAWarning) {
  board_ = BoardGeometry{8, 6, 0.025};
  WriteViews(TestCamera(false), 4, 3);
  const RunResult r = RunGraspkit(Intrinsics(" --board 8x6 --square-m 0.025 --distortion 0"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err.rfind("graspkit: warning: a 8x6 board (cols + rows even) looks the same turned by 180 degrees", 0),
            0u)
      << r.err;
  EXPECT_NE(r.err.find("asymmetric board such as 9x6"), std::string::npos) << r.err;
  EXPECT_NE(r.out.find("distortion           none"), std::string::npos) << r.out;
}

TEST_F(CalibrateCli, IntrinsicsErrorsAreOneLine) {
  ExpectOneLineError(RunGraspkit(Intrinsics()), 1, "does not exist");
  fs::create_directories(Path("images"));
  ExpectOneLineError(RunGraspkit(Intrinsics()), 1,
                     "--images: no .png, .jpg, .jpeg, .bmp, .tif or .tiff images in");
  cv::imwrite(Path("images/a.png").string(), cv::Mat(48, 64, CV_8UC1, cv::Scalar(200)));
  std::ofstream(Path("images/b.png")) << "broken";
  ExpectOneLineError(RunGraspkit(Intrinsics()), 1,
                     "intrinsics calibration needs at least 3 views with the board found, got 0 of 2 (a.png: "
                     "chessboard of 9x6 inner corners not found; b.png: ");
  const std::string images = "calibrate intrinsics --images " + Q("images") + " -o " + Q("camera.json");
  ExpectOneLineError(RunGraspkit(images + " --board 9by6 --square-m 0.02"), 2,
                     "must be COLSxROWS inner corners");
  ExpectOneLineError(RunGraspkit(images + " --board 1x6 --square-m 0.02"), 2, "got \"1x6\"");
  ExpectOneLineError(RunGraspkit(images + " --board 9x6 --square-m 0"), 2, "--square-m");
  ExpectOneLineError(RunGraspkit(images + " --board 9x6"), 2, "--square-m");
  ExpectOneLineError(RunGraspkit(images), 2, "the board is required");
  WriteJson(Path("board.json"), {{"cols", 9}, {"rows", 6}, {"square", 0.025}});
  ExpectOneLineError(RunGraspkit(images + " --board-file " + Q("board.json") + kBoard), 2, "excludes");
  ExpectOneLineError(RunGraspkit(images + " --board-file " + Q("board.json")), 1,
                     "board.json: chessboard: unknown key \"square\"");
  ExpectOneLineError(RunGraspkit(images + kBoard + " --distortion 6"), 2, "--distortion");
  const RunResult r =
      RunGraspkit("calibrate intrinsics --images " + Q("images") + kBoard + " -o " + Q("no/camera.json"));
  ExpectOneLineError(r, 1, "cannot write");
  EXPECT_FALSE(fs::exists(Path("camera.json")));
}

// An eye-to-hand cell in numbers: a camera 0.9 m above the table looking down, the board held
// by the flange; the robot poses that put the board where the camera sees it; the views rendered
// from them. calibrate hand-eye must find X_BC again.
class CalibrateHandEyeCli : public CalibrateCli {
 protected:
  void SetUp() override {
    K_ = TestCamera(true);
    X_BC_ = Pose(0.55, 0.08, 0.9, 3.1, 0.05, 1.6);
    const Eigen::Isometry3d X_FM = Pose(0.03, -0.06, 0.04, 0.1, 3.05, 0.4);
    const std::vector<Eigen::Isometry3d> X_CM = WriteViews(K_, 8, 5);
    // The same views read as eye-in-hand: the camera on the flange (X_FC), the board on the table (X_BM).
    X_FC_ = Pose(0.04, -0.01, 0.09, 0.02, -0.03, 1.57);
    const Eigen::Isometry3d X_BM = Pose(0.5, 0.1, 0.0, 3.1, 0.0, 0.3);
    json to_hand = json::array(), in_hand = json::array();
    for (size_t k = 0; k < X_CM.size(); ++k) {
      to_hand.push_back(ViewJson(k, X_BC_ * X_CM[k] * X_FM.inverse()));
      in_hand.push_back(ViewJson(k, X_BM * (X_FC_ * X_CM[k]).inverse()));
    }
    poses_ = {{"views", to_hand}};
    WriteJson(Path("poses.json"), poses_);
    WriteJson(Path("poses_in_hand.json"), {{"views", in_hand}});
    WriteJson(Path("camera.json"), CameraJson(K_));
  }
  static json ViewJson(size_t k, const Eigen::Isometry3d& X_BF) {
    const Eigen::AngleAxisd a(X_BF.linear());
    const Eigen::Vector3d rv = a.angle() * a.axis();
    const Eigen::Vector3d& p = X_BF.translation();
    return {{"image", ViewName(static_cast<int>(k))},
            {"position_m", {p.x(), p.y(), p.z()}},
            {"rotation_vector_rad", {rv.x(), rv.y(), rv.z()}}};
  }
  std::string HandEye(const std::string& flags = "") const {
    return "calibrate hand-eye --images " + Q("images") + " --robot-poses " + Q("poses.json") + kBoard +
           " --camera " + Q("camera.json") + " -o " + Q("X_BC.json") + flags;
  }

  CameraIntrinsics K_;
  Eigen::Isometry3d X_BC_, X_FC_;
  json poses_;
};

TEST_F(CalibrateHandEyeCli, RecoversTheCameraInTheBase) {
  const RunResult r = RunGraspkit(HandEye(" --json"));
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = r.json();
  const Eigen::Isometry3d X_BC = MatrixOf(ReadJson(Path("X_BC.json")).at("X_BC"));
  const double t_mm = 1000 * (X_BC.translation() - X_BC_.translation()).norm();
  const double r_deg = Eigen::AngleAxisd(X_BC.linear().transpose() * X_BC_.linear()).angle() * 180 / M_PI;
  std::printf("[ measured ] chosen (park) X_BC error %.3f mm %.4f deg\n", t_mm, r_deg);
  EXPECT_LT(t_mm, 2.0);
  EXPECT_LT(r_deg, 0.2);
  EXPECT_EQ(j.at("setup"), "eye-to-hand");
  EXPECT_EQ(j.at("method"), "park");
  EXPECT_EQ(j.at("views").size(), 8u);
  EXPECT_TRUE(j.contains("X_FM"));
  EXPECT_LT(j.at("residuals").at("median_translation_mm").get<double>(), 2.0);
  ASSERT_EQ(j.at("methods").size(), 5u);
  for (const json& m : j.at("methods")) {
    ASSERT_TRUE(m.at("ok").get<bool>()) << m.dump();
    const Eigen::Isometry3d X = MatrixOf(m.at("X_BC"));
    const double mt = 1000 * (X.translation() - X_BC_.translation()).norm();
    const double mr = Eigen::AngleAxisd(X.linear().transpose() * X_BC_.linear()).angle() * 180 / M_PI;
    std::printf("[ measured ] %-10s X_BC error %.3f mm %.4f deg\n", m.at("method").get<std::string>().c_str(),
                mt, mr);
  }
  EXPECT_LT(j.at("spread").at("translation_mm").get<double>(), 5.0);
  // Text, and another method.
  const RunResult text = RunGraspkit(HandEye(" --method tsai"));
  ASSERT_EQ(text.code, 0) << text.err;
  for (const char* needle :
       {"hand-eye (eye-to-hand, tsai) from 8 of 8 views", "X_BC (camera in base)", "(board in flange)",
        "residuals            median", "spread across methods", "daniilidis", "wrote "}) {
    EXPECT_NE(text.out.find(needle), std::string::npos) << needle << " in:\n" << text.out;
  }
}

TEST_F(CalibrateHandEyeCli, EyeInHandWritesTheCameraInTheFlange) {
  const std::string cmd = "calibrate hand-eye --setup eye-in-hand --images " + Q("images") +
                          " --robot-poses " + Q("poses_in_hand.json") + kBoard + " --camera " +
                          Q("camera.json") + " -o " + Q("X_FC.json");
  const RunResult r = RunGraspkit(cmd + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const json written = ReadJson(Path("X_FC.json"));
  ASSERT_TRUE(written.contains("X_FC")) << written.dump();
  EXPECT_EQ(written.size(), 1u);
  const Eigen::Isometry3d X_FC = MatrixOf(written.at("X_FC"));
  const double t_mm = 1000 * (X_FC.translation() - X_FC_.translation()).norm();
  const double r_deg = Eigen::AngleAxisd(X_FC.linear().transpose() * X_FC_.linear()).angle() * 180 / M_PI;
  std::printf("[ measured ] eye-in-hand (park) X_FC error %.3f mm %.4f deg\n", t_mm, r_deg);
  EXPECT_LT(t_mm, 2.0);
  EXPECT_LT(r_deg, 0.2);
  EXPECT_TRUE(r.json().contains("X_BM"));
}

TEST_F(CalibrateHandEyeCli, ErrorsAreOneLine) {
  ExpectOneLineError(RunGraspkit(HandEye(" --method best")), 2, "unknown hand-eye method \"best\"");
  ExpectOneLineError(RunGraspkit(HandEye(" --setup eye-on-hand")), 2,
                     "unknown hand-eye setup \"eye-on-hand\"");
  ExpectOneLineError(RunGraspkit(HandEye(" --robot ur10")), 2, "--robot");
  // poses.json: an unknown key, then a view whose image is missing and fewer than 3 views left.
  json bad = poses_;
  bad["views"][1]["tcp_m"] = 0.1;
  WriteJson(Path("poses.json"), bad);
  ExpectOneLineError(RunGraspkit(HandEye()), 1,
                     "poses.json: robot poses: views[1] (\"view_001.png\"): unknown key \"tcp_m\"");
  bad = poses_;
  bad["views"] = json::array(
      {poses_["views"][0], poses_["views"][1], {{"image", "gone.png"}, {"joints_rad", {0, -1, 1, 0, 1, 0}}}});
  WriteJson(Path("poses.json"), bad);
  ExpectOneLineError(RunGraspkit(HandEye()), 1, "gives joints_rad but no robot is named");
  bad["robot"] = "ur5";
  WriteJson(Path("poses.json"), bad);
  ExpectOneLineError(
      RunGraspkit(HandEye()), 1,
      "hand-eye calibration needs at least 3 views with the board found, got 2 of 3 (gone.png: file not "
      "found)");
  WriteJson(Path("poses.json"), poses_);
  // camera.json for another image size.
  CameraIntrinsics small = K_;
  small.width = 320;
  small.height = 240;
  WriteJson(Path("camera.json"), CameraJson(small));
  ExpectOneLineError(RunGraspkit(HandEye()), 1, "view_000.png: image is 640x480, expected 320x240");
  EXPECT_FALSE(fs::exists(Path("X_BC.json")));
}

}  // namespace
}  // namespace graspkit::test
