#include "graspkit/core/camera.h"

#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace graspkit {
namespace {

const CameraIntrinsics kK{615.0, 612.0, 319.5, 239.5, 640, 480};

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

}  // namespace
}  // namespace graspkit
