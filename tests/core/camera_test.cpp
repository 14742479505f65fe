#include "graspkit/core/camera.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace graspkit {
namespace {

const CameraIntrinsics kK{615.0, 612.0, 319.5, 239.5, 640, 480, {}};

TEST(Camera, ProjectUnprojectRoundTrip) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0, 640), v(0, 480), z(0.2, 3.0);
  for (int i = 0; i < 500; ++i) {
    const double uu = u(rng), vv = v(rng), zz = z(rng);
    const Eigen::Vector2d px = Project(kK, Deproject(kK, uu, vv, zz));
    EXPECT_NEAR(px.x(), uu, 1e-9);
    EXPECT_NEAR(px.y(), vv, 1e-9);
  }
}

TEST(Camera, DeprojectByHand) {
  // (u − cx)/fx · Z with u = cx + fx → X = Z.
  const Eigen::Vector3d p = Deproject(kK, 319.5 + 615.0, 239.5 - 306.0, 2.0);
  EXPECT_NEAR(p.x(), 2.0, 1e-12);
  EXPECT_NEAR(p.y(), -1.0, 1e-12);
  EXPECT_NEAR(p.z(), 2.0, 1e-12);
}

TEST(Camera, DeprojectRejectsBadDepth) {
  EXPECT_THROW(Deproject(kK, 1, 1, 0.0), std::invalid_argument);
  EXPECT_THROW(Deproject(kK, 1, 1, NAN), std::invalid_argument);
  EXPECT_THROW(Project(kK, {0, 0, -1}), std::invalid_argument);
}

TEST(Camera, ValidateNamesTheField) {
  CameraIntrinsics K = kK;
  K.fy = -1;
  try {
    K.Validate();
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("fy"), std::string::npos) << e.what();
  }
}

TEST(Camera, RobustDepthIsTheMedianOfValidPixels) {
  std::vector<float> d(5 * 5, 1.0f);
  d[12] = NAN;   // centre is a hole
  d[11] = 0.0f;  // zero = missing
  d[13] = 5.0f;  // an outlier
  d[7] = 1.2f;
  const DepthImageView view{d.data(), 5, 5, 0};
  const DepthReading r = RobustDepthAt(view, 2, 2, {1, 0.05, 10});
  ASSERT_TRUE(r);
  EXPECT_EQ(r.window_pixels, 9);
  EXPECT_EQ(r.valid_pixels, 7);
  EXPECT_NEAR(*r.depth_m, 1.0, 1e-6);
}

TEST(Camera, RobustDepthEvenCountAveragesTheMiddlePair) {
  std::vector<float> d{1.0f, 2.0f, 3.0f, 4.0f};
  const DepthImageView view{d.data(), 2, 2, 0};
  const DepthReading r = RobustDepthAt(view, 0, 0, {1, 0.05, 10});
  ASSERT_TRUE(r);
  EXPECT_NEAR(*r.depth_m, 2.5, 1e-6);
}

TEST(Camera, NoValidDepthIsAnExplicitResult) {
  std::vector<float> d(9, NAN);
  d[0] = 0.0f;
  const DepthImageView view{d.data(), 3, 3, 0};
  const DepthReading r = RobustDepthAt(view, 1, 1, {1, 0.05, 10});
  EXPECT_FALSE(r);
  EXPECT_EQ(r.valid_pixels, 0);
  EXPECT_EQ(r.window_pixels, 9);
}

TEST(Camera, RobustDepthRejectsOutsidePixels) {
  std::vector<float> d(9, 1.0f);
  const DepthImageView view{d.data(), 3, 3, 0};
  EXPECT_THROW(RobustDepthAt(view, 3.6, 1), std::invalid_argument);
  EXPECT_THROW(RobustDepthAt(view, NAN, 1), std::invalid_argument);
  EXPECT_THROW(RobustDepthAt(DepthImageView{}, 0, 0), std::invalid_argument);
}

TEST(Camera, HugeWindowIsTheWholeImage) {
  std::vector<float> d{1.0f, 2.0f, 3.0f, 4.0f, 5.0f, 6.0f};
  const DepthImageView view{d.data(), 3, 2, 0};
  const DepthReading r = RobustDepthAt(view, 0, 0, {2000000000, 0.05, 10});
  ASSERT_TRUE(r);
  EXPECT_EQ(r.window_pixels, 6);
  EXPECT_NEAR(*r.depth_m, 3.5, 1e-6);
}

TEST(Camera, RowStrideIsHonoured) {
  // A 2×2 view into a 3-wide buffer.
  std::vector<float> d{1, 2, 99, 3, 4, 99};
  const DepthImageView view{d.data(), 2, 2, 3};
  EXPECT_EQ(view.at(1, 1), 4.0f);
  EXPECT_NEAR(*RobustDepthAt(view, 1, 1, {0, 0.05, 10}).depth_m, 4.0, 1e-6);
}


// Realistic calibrations: a webcam-like barrel lens (5 coefficients) and a wide-angle lens in the
// rational model (8 coefficients, of the size Azure Kinect's factory calibration has).
CameraIntrinsics WithDistortion(std::vector<double> d) {
  CameraIntrinsics K = kK;
  K.distortion = std::move(d);
  return K;
}
const std::vector<double> kFive{-0.28, 0.09, 0.0012, -0.0008, -0.012};
const std::vector<double> kEight{0.59, -2.9, 0.0007, -0.0002, 1.6, 0.47, -2.7, 1.5};

TEST(CameraDistortion, ProjectDeprojectRoundTripOverTheImage) {
  for (const auto& coefficients : {std::vector<double>{-0.28, 0.09, 0.0012, -0.0008}, kFive, kEight}) {
    const CameraIntrinsics K = WithDistortion(coefficients);
    double worst_px = 0;
    for (int v = 0; v <= 480; v += 20) {
      for (int u = 0; u <= 640; u += 20) {
        const double z = 0.3 + 0.001 * (u + v);
        const Eigen::Vector3d p_C = Deproject(K, u, v, z);
        EXPECT_DOUBLE_EQ(p_C.z(), z);
        const Eigen::Vector2d px = Project(K, p_C);
        worst_px = std::max(worst_px, (px - Eigen::Vector2d(u, v)).norm());
        const Eigen::Vector2d back = DistortPixel(K, UndistortPixel(K, u, v).x(), UndistortPixel(K, u, v).y());
        worst_px = std::max(worst_px, (back - Eigen::Vector2d(u, v)).norm());
      }
    }
    EXPECT_LT(worst_px, 1e-6) << coefficients.size() << " coefficients";
  }
}

TEST(CameraDistortion, DeprojectInvertsProject) {
  const CameraIntrinsics K = WithDistortion(kEight);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> xy(-0.45, 0.45), z(0.2, 3.0);
  for (int i = 0; i < 200; ++i) {
    const double zz = z(rng);
    const Eigen::Vector3d p_C(xy(rng) * zz, xy(rng) * zz, zz);
    const Eigen::Vector2d px = Project(K, p_C);
    EXPECT_LT((Deproject(K, px.x(), px.y(), zz) - p_C).norm(), 1e-9);
  }
}

TEST(CameraDistortion, TheLensMovesPixels) {
  // Barrel distortion pulls a corner towards the centre; the centre stays put.
  const CameraIntrinsics K = WithDistortion(kFive);
  const Eigen::Vector2d corner = DistortPixel(K, 0, 0);
  EXPECT_GT(corner.x(), 10.0);
  EXPECT_GT(corner.y(), 10.0);
  EXPECT_LT((DistortPixel(K, K.cx, K.cy) - Eigen::Vector2d(K.cx, K.cy)).norm(), 1e-9);
  EXPECT_LT((UndistortPixel(K, corner.x(), corner.y()) - Eigen::Vector2d(0, 0)).norm(), 1e-6);
}

TEST(CameraDistortion, NoDistortionIsUnchanged) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-100, 740), v(-100, 580), z(0.2, 3.0);
  for (int i = 0; i < 100; ++i) {
    const double uu = u(rng), vv = v(rng), zz = z(rng);
    EXPECT_EQ(UndistortPixel(kK, uu, vv), Eigen::Vector2d(uu, vv));
    EXPECT_EQ(DistortPixel(kK, uu, vv), Eigen::Vector2d(uu, vv));
    const Eigen::Vector3d p = Deproject(kK, uu, vv, zz);
    EXPECT_EQ(p, Eigen::Vector3d((uu - kK.cx) / kK.fx * zz, (vv - kK.cy) / kK.fy * zz, zz));
    EXPECT_EQ(Project(kK, p), Eigen::Vector2d(kK.fx * p.x() / p.z() + kK.cx, kK.fy * p.y() / p.z() + kK.cy));
  }
  // All-zero coefficients are the identity too (to rounding).
  const CameraIntrinsics K0 = WithDistortion({0, 0, 0, 0, 0});
  EXPECT_LT((UndistortPixel(K0, 12.5, 470.25) - Eigen::Vector2d(12.5, 470.25)).norm(), 1e-12);
}

TEST(CameraDistortion, ErrorsNameTheValue) {
  // k1 = -0.5 folds over at r² = 2/3: no ideal point distorts to normalised radius 1.
  const CameraIntrinsics folded = WithDistortion({-0.5, 0, 0, 0});
  try {
    UndistortPixel(folded, kK.cx + kK.fx, kK.cy);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("cannot undistort pixel (934.5, 239.5)"), std::string::npos) << e.what();
  }
  EXPECT_THROW(Deproject(folded, kK.cx + kK.fx, kK.cy, 1.0), std::invalid_argument);
  EXPECT_THROW(UndistortPixel(WithDistortion(kFive), NAN, 1), std::invalid_argument);
  EXPECT_THROW(DistortNormalized(WithDistortion({0.1, 0.2, 0.3}), {0, 0}), std::invalid_argument);
  EXPECT_THROW(WithDistortion({0.1, 0.2, 0.3}).Validate(), std::invalid_argument);
  EXPECT_THROW(WithDistortion({0.1, 0.2, NAN, 0}).Validate(), std::invalid_argument);
}

// Where the distortion does not invert is found over the part of the image asked for, naming
// the first pixel: k1 = −5 folds over about 100 px from the centre, inside the middle half.
TEST(CameraDistortion, InvertibilityIsCheckedOverTheRegionAsked) {
  EXPECT_NO_THROW(CheckDistortionInvertible(kK));
  EXPECT_NO_THROW(CheckDistortionInvertible(WithDistortion({-0.28, 0.09, 0.0012, -0.0008, -0.012})));
  const CameraIntrinsics folded = WithDistortion({-5.0, 0.0, 0.0, 0.0});
  EXPECT_NO_THROW(CheckDistortionInvertible(folded, 0.2));
  for (double fraction : {0.5, 1.0}) {
    try {
      CheckDistortionInvertible(folded, fraction);
      FAIL() << "expected std::invalid_argument";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("the distortion cannot be undone at pixel ("), std::string::npos)
          << e.what();
      EXPECT_NE(std::string(e.what()).find("of the 640x480 image"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(CheckDistortionInvertible(folded, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace graspkit
