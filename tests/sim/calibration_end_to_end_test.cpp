// Issue 15's proof: calibrating from simulated views gives back the simulator's camera and
// hand-eye transform (docs/calibration.md has the numbers against the view count and method).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "graspkit/calibration/hand_eye_views.h"
#include "graspkit/calibration/intrinsics_calibration.h"
#include "graspkit/core/error.h"
#include "graspkit/sim/calibration_views.h"
#include "graspkit/sim_bridge/frame_image.h"

namespace graspkit {
namespace {

using calibration::ChessboardSpec;

TEST(CalibrationInSimulation, TenViewsGiveBackTheCameraAndTheHandEyeTransform) {
  sim::CalibrationViewParams p;
  p.views = 10;
  p.seed = 11;
  sim::CalibrationViewSet set;
  try {
    set = sim::RenderCalibrationViews({}, p);
  } catch (const DataError& e) {
    if (std::string(e.what()).find("EGL") != std::string::npos) GTEST_SKIP() << "no headless EGL: " << e.what();
    throw;
  }
  const ChessboardSpec board{set.board.cols, set.board.rows, set.board.square_m};
  std::vector<calibration::NamedImage> images;
  std::vector<calibration::RobotPoseView> poses;
  for (size_t i = 0; i < set.views.size(); ++i) {
    const std::string name = sim::CalibrationViewImage(static_cast<int>(i));
    images.push_back({name, sim::BgrImageOf(set.views[i].frame)});
    poses.push_back({name, set.views[i].X_BF, set.views[i].q});
  }
  const calibration::BoardObservations seen = calibration::FindChessboards(images, board);
  ASSERT_EQ(seen.found.size(), set.views.size()) << "every view's board is found";
  const calibration::IntrinsicsCalibration intr = calibration::CalibrateIntrinsics(seen.found, seen.image_size, board);
  const CameraIntrinsics& K = intr.K;
  const CameraIntrinsics& truth = set.camera;
  std::printf("fx %.2f (truth %.2f), fy %.2f, cx %.2f (truth %.2f), cy %.2f (truth %.2f), rms %.3f px\n", K.fx,
              truth.fx, K.fy, K.cx, truth.cx, K.cy, truth.cy, intr.rms_px);
  EXPECT_LT(std::abs(K.fx / truth.fx - 1), 0.005);
  EXPECT_LT(std::abs(K.fy / truth.fy - 1), 0.005);
  EXPECT_LT(intr.rms_px, 0.2);

  const calibration::HandEyeComparison cmp =
      calibration::CalibrateHandEyeFromViews(seen, poses, board, K, calibration::HandEyeSetup::kEyeToHand,
                                             calibration::HandEyeMethod::kPark)
          .comparison;
  for (const calibration::HandEyeMethodResult& m : cmp.methods) {
    ASSERT_TRUE(m.ok) << calibration::HandEyeMethodName(m.method) << ": " << m.error;
    const calibration::PoseDifference e = calibration::DifferenceBetween(m.result.X_camera, set.X_BC);
    std::printf("%-10s X_BC error %.3f mm %.4f deg\n", calibration::HandEyeMethodName(m.method).c_str(),
                e.translation_mm, e.rotation_deg);
    // Tsai-Lenz is the least accurate of the five here (docs/calibration.md): a looser bound.
    const bool tsai = m.method == calibration::HandEyeMethod::kTsai;
    EXPECT_LT(e.translation_mm, tsai ? 5.0 : 2.0) << calibration::HandEyeMethodName(m.method);
    EXPECT_LT(e.rotation_deg, tsai ? 1.0 : 0.2) << calibration::HandEyeMethodName(m.method);
  }
  const calibration::PoseDifference board_error = calibration::DifferenceBetween(cmp.chosen.X_board, set.X_FM);
  EXPECT_LT(board_error.translation_mm, 2.0);
  EXPECT_LT(board_error.rotation_deg, 0.2);
}

}  // namespace
}  // namespace graspkit
