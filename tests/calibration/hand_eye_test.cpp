// CalibrateHandEye on exact and slightly noisy synthetic poses (no images), both set-ups, every
// method; then the refusals.
#include "graspkit/calibration/hand_eye.h"
#include "graspkit/calibration/hand_eye_views.h"

#include <cstdio>
#include <random>

#include <gtest/gtest.h>

#include "calibration/board_render.h"
#include "graspkit/core/error.h"

namespace graspkit::calibration {
namespace {

using test::Pose;

// X perturbed by Gaussian noise: sigma_m on the translation, sigma_rad on the rotation.
Eigen::Isometry3d Noisy(const Eigen::Isometry3d& X, std::mt19937& rng, double sigma_m, double sigma_rad) {
  std::normal_distribution<double> n(0, 1);
  const Eigen::Vector3d w(n(rng) * sigma_rad, n(rng) * sigma_rad, n(rng) * sigma_rad);
  Eigen::Isometry3d out = X;
  if (w.norm() > 0)
    out.linear() = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix() * X.linear();
  out.translation() += Eigen::Vector3d(n(rng), n(rng), n(rng)) * sigma_m;
  return out;
}

struct Scene {
  HandEyeSetup setup;
  Eigen::Isometry3d X_camera, X_board;  // X_BC, X_FM (eye-to-hand) or X_FC, X_BM (eye-in-hand)
  std::vector<Eigen::Isometry3d> X_BF, X_CM;
};

// Board poses a camera could see (board_render.h's), the robot poses that put the board there,
// and X_CM with noise as solvePnP would give it.
Scene MakeScene(HandEyeSetup setup, int n, double sigma_m, double sigma_rad, unsigned seed) {
  Scene s;
  s.setup = setup;
  const bool to_hand = setup == HandEyeSetup::kEyeToHand;
  s.X_camera = to_hand ? Pose(0.55, 0.08, 0.95, 3.1, 0.05, 1.6) : Pose(0.04, -0.01, 0.09, 0.02, -0.03, 1.57);
  s.X_board = to_hand ? Pose(0.03, -0.06, 0.04, 0.1, 3.05, 0.4) : Pose(0.5, 0.1, 0.0, 3.1, 0.0, 0.3);
  std::mt19937 rng(seed);
  for (const Eigen::Isometry3d& X_CM : test::VariedBoardPoses(test::BoardGeometry{}, n, seed)) {
    // eye-to-hand: X_BF·X_FM = X_BC·X_CM; eye-in-hand: X_BF·X_FC·X_CM = X_BM.
    s.X_BF.push_back(to_hand ? s.X_camera * X_CM * s.X_board.inverse()
                             : s.X_board * (s.X_camera * X_CM).inverse());
    s.X_CM.push_back(Noisy(X_CM, rng, sigma_m, sigma_rad));
  }
  return s;
}

class HandEyeMethods : public ::testing::TestWithParam<std::tuple<HandEyeSetup, HandEyeMethod>> {};

TEST_P(HandEyeMethods, RecoverTheCameraFromNoisyPoses) {
  const auto [setup, method] = GetParam();
  const Scene s = MakeScene(setup, 15, 5e-5, 1e-4, 11);  // 0.05 mm, 0.006 deg
  const HandEyeCalibration c = CalibrateHandEye(s.X_BF, s.X_CM, setup, method);
  const PoseDifference camera = DifferenceBetween(c.X_camera, s.X_camera);
  const PoseDifference board = DifferenceBetween(c.X_board, s.X_board);
  std::printf(
      "[ measured ] %s %-10s camera %.4f mm %.5f deg  board %.4f mm %.5f deg  residual median %.4f mm "
      "%.5f deg\n",
      HandEyeSetupName(setup).c_str(), HandEyeMethodName(method).c_str(), camera.translation_mm,
      camera.rotation_deg, board.translation_mm, board.rotation_deg, c.summary.median_translation_mm,
      c.summary.median_rotation_deg);
  EXPECT_EQ(c.setup, setup);
  EXPECT_EQ(c.method, method);
  EXPECT_LT(camera.translation_mm, 0.5);
  EXPECT_LT(camera.rotation_deg, 0.05);
  EXPECT_LT(board.translation_mm, 0.5);
  EXPECT_LT(board.rotation_deg, 0.05);
  ASSERT_EQ(c.residuals.size(), 15u);
  EXPECT_LT(c.summary.median_translation_mm, 0.5);
  EXPECT_LT(c.summary.max_rotation_deg, 0.05);
  EXPECT_LE(c.summary.median_translation_mm, c.summary.max_translation_mm);
}

INSTANTIATE_TEST_SUITE_P(All, HandEyeMethods,
                         ::testing::Combine(::testing::Values(HandEyeSetup::kEyeToHand,
                                                              HandEyeSetup::kEyeInHand),
                                            ::testing::ValuesIn(AllHandEyeMethods())));

TEST(CalibrateHandEye, ExactPosesGiveZeroResiduals) {
  for (const HandEyeSetup setup : {HandEyeSetup::kEyeToHand, HandEyeSetup::kEyeInHand}) {
    const Scene s = MakeScene(setup, 8, 0, 0, 3);
    const HandEyeCalibration c = CalibrateHandEye(s.X_BF, s.X_CM, setup, HandEyeMethod::kPark);
    EXPECT_LT(DifferenceBetween(c.X_camera, s.X_camera).translation_mm, 1e-6);
    EXPECT_LT(c.summary.max_translation_mm, 1e-6);
    EXPECT_LT(c.summary.max_rotation_deg, 1e-6);
  }
}

TEST(CalibrateHandEye, AViewThatDoesNotFitHasTheLargestResidual) {
  Scene s = MakeScene(HandEyeSetup::kEyeToHand, 10, 0, 0, 5);
  s.X_CM[4].translation() += Eigen::Vector3d(0.004, 0, 0);  // 4 mm off
  const HandEyeCalibration c = CalibrateHandEye(s.X_BF, s.X_CM, s.setup, HandEyeMethod::kTsai);
  for (size_t i = 0; i < c.residuals.size(); ++i) {
    if (i != 4) {
      EXPECT_LT(c.residuals[i].translation_mm, c.residuals[4].translation_mm) << i;
    }
  }
  EXPECT_EQ(c.summary.max_translation_mm, c.residuals[4].translation_mm);
  EXPECT_GT(c.residuals[4].translation_mm, 2.0);
}

TEST(CompareHandEyeMethods, EveryMethodAgreesOnGoodData) {
  const Scene s = MakeScene(HandEyeSetup::kEyeToHand, 12, 5e-5, 1e-4, 21);
  const HandEyeComparison cmp = CompareHandEyeMethods(s.X_BF, s.X_CM, s.setup, HandEyeMethod::kPark);
  EXPECT_EQ(cmp.chosen.method, HandEyeMethod::kPark);
  ASSERT_EQ(cmp.methods.size(), 5u);
  for (size_t k = 0; k < cmp.methods.size(); ++k) {
    const HandEyeMethodResult& m = cmp.methods[k];
    EXPECT_EQ(m.method, AllHandEyeMethods()[k]);
    EXPECT_TRUE(m.ok) << m.error;
    EXPECT_LE(m.from_chosen.translation_mm, cmp.spread.translation_mm);
  }
  EXPECT_EQ(cmp.methods[1].from_chosen.translation_mm, 0.0);
  EXPECT_LT(cmp.spread.translation_mm, 0.5);
  EXPECT_LT(cmp.spread.rotation_deg, 0.05);
}

TEST(CalibrateHandEye, RefusesTooFewViewsAndDegenerateMotion) {
  const Scene s = MakeScene(HandEyeSetup::kEyeToHand, 6, 0, 0, 9);
  const std::vector<Eigen::Isometry3d> two_bf(s.X_BF.begin(), s.X_BF.begin() + 2);
  const std::vector<Eigen::Isometry3d> two_cm(s.X_CM.begin(), s.X_CM.begin() + 2);
  try {
    CalibrateHandEye(two_bf, two_cm, s.setup, HandEyeMethod::kPark);
    FAIL();
  } catch (const DataError& e) {
    EXPECT_STREQ(e.what(), "hand-eye calibration needs at least 3 views, got 2");
  }
  // The flange only turns about the base's z axis: the rotation about that axis is not determined.
  std::vector<Eigen::Isometry3d> X_BF, X_CM;
  for (int k = 0; k < 5; ++k) {
    X_BF.push_back(Pose(0.4 + 0.02 * k, 0.1, 0.3, 3.1, 0, 0.3 * k));
    X_CM.push_back(s.X_camera.inverse() * X_BF.back() * s.X_board);
  }
  try {
    CalibrateHandEye(X_BF, X_CM, s.setup, HandEyeMethod::kPark);
    FAIL();
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("rotates about one axis only"), std::string::npos) << e.what();
  }
  const std::vector<Eigen::Isometry3d> still(4, Pose(0.4, 0.1, 0.3, 3.1, 0, 0));
  EXPECT_THROW(CalibrateHandEye(still, still, s.setup, HandEyeMethod::kPark), DataError);
  EXPECT_THROW(CalibrateHandEye(s.X_BF, two_cm, s.setup, HandEyeMethod::kPark), std::invalid_argument);
  std::vector<Eigen::Isometry3d> scaled = s.X_CM;
  scaled[1].linear() *= 2.0;
  EXPECT_THROW(CalibrateHandEye(s.X_BF, scaled, s.setup, HandEyeMethod::kPark), std::invalid_argument);
}

TEST(HandEyeNames, RoundTripAndListTheValidNames) {
  for (const HandEyeMethod m : AllHandEyeMethods()) EXPECT_EQ(ParseHandEyeMethod(HandEyeMethodName(m)), m);
  EXPECT_EQ(ParseHandEyeSetup("eye-to-hand"), HandEyeSetup::kEyeToHand);
  EXPECT_EQ(ParseHandEyeSetup(HandEyeSetupName(HandEyeSetup::kEyeInHand)), HandEyeSetup::kEyeInHand);
  try {
    ParseHandEyeMethod("Tsai");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(),
                 "unknown hand-eye method \"Tsai\" (expected tsai, park, horaud, andreff or daniilidis)");
  }
  EXPECT_THROW(ParseHandEyeSetup("eye-on-hand"), std::invalid_argument);
}

// A view whose image has no robot pose is left out with the reason, and counts towards "too few".
TEST(HandEyeFromViews, AViewWithoutAPoseIsRejectedByName) {
  BoardObservations seen;
  seen.image_size = cv::Size(640, 480);
  seen.found.push_back({"a.png", std::vector<cv::Point2f>(54, cv::Point2f(1, 1))});
  seen.rejected.push_back({"b.png", "board not found"});
  const CameraIntrinsics K{600, 600, 320, 240, 640, 480, {}};
  try {
    CalibrateHandEyeFromViews(seen, {}, ChessboardSpec{9, 6, 0.02}, K, HandEyeSetup::kEyeToHand,
                              HandEyeMethod::kPark);
    FAIL() << "expected a DataError";
  } catch (const DataError& e) {
    EXPECT_STREQ(e.what(),
                 "hand-eye calibration needs at least 3 views with the board found, got 0 of 2 (b.png: board not "
                 "found; a.png: no robot pose for this image)");
  }
}

}  // namespace
}  // namespace graspkit::calibration
