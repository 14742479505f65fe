// The detector's diagnosis (graspkit/nets/diagnose.h): recall on hand-made boxes, the size
// buckets, and a tiny untrained model run over a written folder, its counts cross-checked.
#include "graspkit/nets/diagnose.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <nlohmann/json.hpp>

#include "nets/checkpoint.h"
#include "nets/grasp_rcnn.h"
#include "test_util.h"
#include "tiny_model.h"

namespace graspkit::nets {
namespace {

// The ground truth is measured as training sees it: GraspsToTargets' boxes.
TEST(Diagnose, GraspBoxIsTheUnrotatedRectangle) {
  Grasp g;
  g.x = 50;
  g.y = 40;
  g.w = 20;
  g.h = 10;
  g.theta = 1.0;  // ignored: the angle is the head's class, not the box's
  const torch::Tensor b = GraspsToTargets({g}, 18, torch::kCPU).boxes.to(torch::kFloat64);
  ASSERT_EQ(b.sizes(), (std::vector<int64_t>{1, 4}));
  EXPECT_DOUBLE_EQ(b[0][0].item<double>(), 40);
  EXPECT_DOUBLE_EQ(b[0][1].item<double>(), 35);
  EXPECT_DOUBLE_EQ(b[0][2].item<double>(), 60);
  EXPECT_DOUBLE_EQ(b[0][3].item<double>(), 45);
}

TEST(Diagnose, BestIousOfHandMadeBoxes) {
  const std::vector<CanvasBox> truth{{0, 0, 10, 10}, {100, 100, 110, 120}, {0, 0, 4, 4}};
  const std::vector<CanvasBox> candidates{{0, 0, 10, 5}, {5, 0, 15, 10}, {100, 100, 110, 120}};
  const std::vector<double> iou = BestIous(truth, candidates);
  ASSERT_EQ(iou.size(), 3u);
  EXPECT_NEAR(iou[0], 0.5, 1e-6);  // half of it, the best of 1/2 and 1/3
  EXPECT_NEAR(iou[1], 1.0, 1e-6);
  EXPECT_NEAR(iou[2], 16.0 / 50.0, 1e-6);  // (0,0,4,4) inside (0,0,10,5): 16 / 50
  const std::vector<double> none = BestIous(truth, {});
  EXPECT_EQ(none, std::vector<double>(3, 0.0));
  EXPECT_TRUE(BestIous({}, candidates).empty());
}

TEST(Diagnose, OpeningBucketsAndTheirLabels) {
  EXPECT_EQ(OpeningBucket(0), 0);
  EXPECT_EQ(OpeningBucket(15.99), 0);
  EXPECT_EQ(OpeningBucket(16), 1);
  EXPECT_EQ(OpeningBucket(31.9), 1);
  EXPECT_EQ(OpeningBucket(32), 2);
  EXPECT_EQ(OpeningBucket(500), 2);
  EXPECT_EQ(OpeningBucketLabel(0), "<16");
  EXPECT_EQ(OpeningBucketLabel(1), "16-32");
  EXPECT_EQ(OpeningBucketLabel(2), ">=32");
  EXPECT_THROW(OpeningBucketLabel(3), std::invalid_argument);
}

TEST(Diagnose, RecallCountsAtHalfAndSevenTenthsInclusiveByBucket) {
  RecallTable t;
  t.Add({0.75, 0.5, 0.49, 0.7}, {8, 20, 40, 40});
  EXPECT_EQ(t.all.truths, 4);
  EXPECT_EQ(t.all.at_05, 3);  // 0.5 counts: the training's positives are IoU >= the threshold
  EXPECT_EQ(t.all.at_07, 2);
  EXPECT_DOUBLE_EQ(t.all.Recall05(), 0.75);
  EXPECT_DOUBLE_EQ(t.all.Recall07(), 0.5);
  EXPECT_EQ(t.by_opening[0].truths, 1);
  EXPECT_EQ(t.by_opening[0].at_07, 1);
  EXPECT_EQ(t.by_opening[1].at_05, 1);
  EXPECT_EQ(t.by_opening[1].at_07, 0);
  EXPECT_EQ(t.by_opening[2].truths, 2);
  EXPECT_EQ(t.by_opening[2].at_05, 1);
  EXPECT_EQ(t.by_opening[2].at_07, 1);
  EXPECT_DOUBLE_EQ(RecallCounts{}.Recall05(), 0.0);
  EXPECT_THROW(t.Add({0.5}, {}), std::invalid_argument);
}

TEST(Diagnose, SpreadOfASample) {
  const Spread s = SpreadOf({5, 1, 4, 2, 3});
  EXPECT_EQ(s.count, 5);
  EXPECT_DOUBLE_EQ(s.min, 1);
  EXPECT_DOUBLE_EQ(s.p25, 2);
  EXPECT_DOUBLE_EQ(s.median, 3);
  EXPECT_DOUBLE_EQ(s.max, 5);
  EXPECT_EQ(SpreadOf({}).count, 0);
}

// The nets suites' tiny model without the stage-2 heads: the diagnosis is stage 1's.
ModelConfig TinyConfig() {
  ModelConfig c = test::TinyConfig();
  c.segmentation_channels = 0;
  c.center_channels = 0;
  return c;
}

// The stages Detect reports are the detections it returns: the kept candidates, in order.
TEST(Diagnose, DetectStagesHoldTheDetections) {
  torch::manual_seed(4);
  GraspRcnn model(TinyConfig());
  model->eval();
  torch::NoGradGuard no_grad;
  const torch::Tensor x = torch::randn({2, 3, 64, 96});
  std::vector<DetectionStages> stages;
  const std::vector<RawDetections> with = model->Detect(x, &stages);
  const std::vector<RawDetections> without = model->Detect(x);
  ASSERT_EQ(stages.size(), 2u);
  for (size_t b = 0; b < 2; ++b) {
    const DetectionStages& s = stages[b];
    EXPECT_TRUE(torch::equal(with[b].boxes, without[b].boxes));
    EXPECT_TRUE(torch::equal(s.candidate_boxes.index_select(0, s.kept), with[b].boxes));
    EXPECT_TRUE(torch::equal(s.candidate_scores.index_select(0, s.kept), with[b].scores));
    EXPECT_TRUE(torch::equal(s.candidate_bins.index_select(0, s.kept), with[b].bins));
    EXPECT_EQ(s.head_deltas.size(0), s.proposals.size(0));
    EXPECT_EQ(s.head_boxes.size(0), s.proposals.size(0));
    EXPECT_LE(s.proposals.size(0), 20);
    EXPECT_GE(s.rpn_candidates.size(0), s.proposals.size(0));
  }
}

// An untrained model over a written folder: every count adds up, and the proposals (a subset of
// the boxes before the RPN's NMS) never recall more than those.
TEST(Diagnose, TinyModelOverAFolderCountsAddUp) {
  test::TempDir dir;
  for (int id = 100; id < 103; ++id) test::WriteSample(dir.path(), id, false);
  torch::manual_seed(5);
  GraspRcnn model(TinyConfig());
  const auto checkpoint = dir.path() / "tiny.pt";
  SaveCheckpoint(checkpoint, model);
  DiagnoseOptions options;
  options.anchor_sizes = {{8, 16, 32, 64}};
  int calls = 0;
  const Diagnosis d =
      DiagnoseDetector(checkpoint, {dir.path().string()}, options, [&](const std::string&, int, int total) {
        ++calls;
        EXPECT_EQ(total, 3);
      });
  EXPECT_EQ(calls, 3);
  ASSERT_EQ(d.folders.size(), 1u);
  const FolderDiagnosis& f = d.folders[0];
  EXPECT_EQ(f.images, 3);
  EXPECT_EQ(f.truths, 6);  // two rectangles per sample
  for (const RecallTable* t : {&f.anchors, &f.alternative_anchors.at(0), &f.rpn_candidates, &f.proposals}) {
    EXPECT_EQ(t->all.truths, 6);
    int sum = 0;
    for (const RecallCounts& b : t->by_opening) sum += b.truths;
    EXPECT_EQ(sum, 6);
    EXPECT_LE(t->all.at_07, t->all.at_05);
  }
  EXPECT_LE(f.proposals.all.at_05, f.rpn_candidates.all.at_05);
  const RankingCounts& r = f.ranking;
  EXPECT_EQ(r.images, 3);
  EXPECT_EQ(r.top1_correct + r.wrong_without_correct + r.wrong_kept_below + r.wrong_suppressed_by_top1 +
                r.wrong_suppressed_by_other + r.wrong_cut,
            3);
  EXPECT_EQ(r.best_of_detections[0], r.top1_correct);
  EXPECT_LE(r.best_of_detections[2], r.any_candidate_correct);
  EXPECT_GT(f.regression.delta_clamp, 20.0);
  const nlohmann::json j = DiagnosisJson(d);
  EXPECT_EQ(j.at("folders").at(0).at("recall").at("proposals").at("all").at("truths"), 6);
  EXPECT_NE(FormatDiagnosis(d).find("| recall of ground-truth boxes"), std::string::npos);
  options.proposals = 5;  // the head sees fewer: the checkpoint's 20 is an inference parameter
  const Diagnosis fewer = DiagnoseDetector(checkpoint, {dir.path().string()}, options);
  EXPECT_EQ(fewer.config.rpn_post_nms_test, 5);
  EXPECT_LE(fewer.folders[0].proposals_per_image, 5.0);
  EXPECT_LE(fewer.folders[0].proposals.all.at_05, f.proposals.all.at_05);
  options.anchor_sizes = {{8, 16, 32}};
  EXPECT_THROW(DiagnoseDetector(checkpoint, {dir.path().string()}, options), std::invalid_argument);
}

}  // namespace
}  // namespace graspkit::nets
