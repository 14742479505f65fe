#include "graspkit/nets/cornell_images.h"

#include <stdexcept>

#include <gtest/gtest.h>

#include "graspkit/core/error.h"
#include "test_util.h"

namespace graspkit::nets {
namespace {

TEST(CornellImages, StreamedImagesHoldAPathAndDecodeToTheSamePixels) {
  test::TempDir dir;
  for (int id : {100, 101, 102}) test::WriteSample(dir.path(), id, false);
  const std::vector<LabeledImage> decoded = LoadCornellImages({dir.path().string()});
  const std::vector<LabeledImage> streamed = LoadCornellImages({dir.path().string()}, {}, ImagePixels::kStreamed);
  ASSERT_EQ(decoded.size(), 3u);
  ASSERT_EQ(streamed.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_TRUE(streamed[i].bgr.empty());  // nothing decoded until it is needed
    EXPECT_FALSE(streamed[i].file.empty());
    EXPECT_EQ(streamed[i].grasps.size(), decoded[i].grasps.size());
    const cv::Mat pixels = PixelsOf(streamed[i]);
    ASSERT_EQ(pixels.size(), decoded[i].bgr.size());
    EXPECT_EQ(cv::norm(pixels, decoded[i].bgr, cv::NORM_INF), 0.0);
    EXPECT_EQ(PixelsOf(decoded[i]).data, decoded[i].bgr.data);  // held pixels are not copied
  }
}

TEST(CornellImages, AStreamedImageThatVanishedIsADataErrorNamingIt) {
  test::TempDir dir;
  test::WriteSample(dir.path(), 100, false);
  const std::vector<LabeledImage> streamed = LoadCornellImages({dir.path().string()}, {}, ImagePixels::kStreamed);
  std::filesystem::remove(streamed.front().file);
  try {
    PixelsOf(streamed.front());
    FAIL() << "expected DataError";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("pcd0100r.png"), std::string::npos) << e.what();
  }
  LabeledImage empty;
  EXPECT_THROW(PixelsOf(empty), std::invalid_argument);
}

}  // namespace
}  // namespace graspkit::nets
