#include "graspkit/nets/cornell_images.h"

#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <gtest/gtest.h>

#include <fstream>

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

// Object masks for the stage-2 heads: a mask file beside the image wins, else the colour
// pseudo-masks; `none` attaches nothing; `depth` skips images without depth.
TEST(CornellImages, ObjectMasksComeFromFilesElseFromColour) {
  test::TempDir dir;
  // Two images of a light table, each with one dark box.
  for (int id : {100, 101}) {
    cv::Mat bgr(120, 160, CV_8UC3, cv::Scalar(225, 230, 232));
    cv::rectangle(bgr, cv::Rect(50, 40, 40, 25), cv::Scalar(40, 60, 150), cv::FILLED);
    const std::string n = test::SampleName(id);
    cv::imwrite((dir.path() / (n + "r.png")).string(), bgr);
    std::ofstream(dir.path() / (n + "cpos.txt")) << "60 50\n80 50\n80 56\n60 56\n";
  }
  cv::Mat file_labels = cv::Mat::zeros(120, 160, CV_16UC1);
  cv::rectangle(file_labels, cv::Rect(10, 10, 20, 20), cv::Scalar(1), cv::FILLED);
  cv::rectangle(file_labels, cv::Rect(100, 80, 20, 20), cv::Scalar(2), cv::FILLED);
  const std::filesystem::path mask_file = dir.path() / "pcd0101mask.png";
  EXPECT_EQ(ObjectMaskFileFor(dir.path() / "pcd0101r.png"), mask_file);
  cv::imwrite(mask_file.string(), file_labels);

  std::vector<LabeledImage> images = LoadCornellImages({dir.path().string()});
  ObjectMaskCounts c = AttachObjectMasks(images, ObjectMaskSource::kAuto);
  EXPECT_EQ(c.from_file, 1);
  EXPECT_EQ(c.from_colour, 1);
  ASSERT_EQ(images[0].object_labels.type(), CV_32SC1);
  ASSERT_EQ(images[0].object_labels.size(), images[0].bgr.size());
  EXPECT_EQ(images[0].object_labels.at<int>(52, 70), 1);  // the box, found by colour
  EXPECT_EQ(images[0].object_labels.at<int>(5, 5), 0);
  EXPECT_EQ(images[1].object_labels.at<int>(90, 110), 2);  // the file's labels, as they are
  EXPECT_EQ(images[1].object_labels.at<int>(52, 70), 0);

  c = AttachObjectMasks(images, ObjectMaskSource::kNone);
  EXPECT_EQ(c.without, 2);
  EXPECT_TRUE(images[0].object_labels.empty());
  c = AttachObjectMasks(images, ObjectMaskSource::kDepth);  // these images have no depth
  EXPECT_EQ(c.without, 2);
  EXPECT_THROW(ParseObjectMaskSource("colours"), std::invalid_argument);

  // A mask file of another size is refused, naming it.
  cv::imwrite(mask_file.string(), cv::Mat::zeros(60, 80, CV_16UC1));
  try {
    AttachObjectMasks(images, ObjectMaskSource::kAuto);
    ADD_FAILURE() << "expected a DataError";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("pcd0101mask.png is 80x60, its image 160x120"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace graspkit::nets
