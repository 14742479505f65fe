// The shipped models/default.pt on the shared Cornell frames (skipped when either is absent).
// These frames were in its training set: this checks that the file loads and behaves, not how
// well it generalises (docs/detector.md has the held-out numbers).
#include <filesystem>

#include <gtest/gtest.h>

#include "graspkit/core/rectangle_metric.h"
#include "graspkit/data/cornell.h"
#include "graspkit/nets/grasp_detector.h"

namespace graspkit::nets {
namespace {

const std::filesystem::path kModel = std::filesystem::path(GRASPKIT_SOURCE_DIR) / "models" / "default.pt";
const std::filesystem::path kFrames = std::filesystem::path(GRASPKIT_SHARED_DIR) / "data" / "cornell";

TEST(ShippedModel, LoadsAndFindsGraspsOnCornellFrames) {
  if (!std::filesystem::exists(kModel)) GTEST_SKIP() << "no " << kModel << " (train one, see docs/detector.md)";
  if (!std::filesystem::exists(kFrames)) GTEST_SKIP() << "no shared Cornell data at " << kFrames;
  DetectorOptions options;
  options.threads = 2;
  const std::unique_ptr<GraspDetector> detector = CreateGraspDetector(kModel, options);
  const ModelConfig& c = detector->config();
  EXPECT_EQ(c.angle_bins, 18);
  const std::vector<CornellSample> samples = ScanCornell(kFrames);
  RectangleMetricAccumulator acc;
  for (size_t i = 0; i < samples.size() && i < 20; i += 2) {
    const cv::Mat bgr = ReadRgb(samples[i]);
    const std::vector<Grasp> grasps = detector->Detect(bgr);
    ASSERT_FALSE(grasps.empty()) << samples[i].name;
    for (size_t k = 1; k < grasps.size(); ++k) EXPECT_GE(grasps[k - 1].score, grasps[k].score);
    EXPECT_GT(grasps[0].x, 0);
    EXPECT_LT(grasps[0].x, bgr.cols);
    EXPECT_LT(grasps[0].y, bgr.rows);
    acc.Add(&grasps[0], LoadLabels(samples[i]).positive);
  }
  EXPECT_EQ(acc.images(), 10);
  // A smoke test, not the accuracy (docs/detector.md, docs/stage2.md): the shipped model scores
  // 0.72 on all 100 frames, which it was trained on, so 10 of them vary around that.
  EXPECT_GE(acc.Accuracy(0.25), 0.5);
}

}  // namespace
}  // namespace graspkit::nets
