// nets::CompareRuns on hand-written work folders, and the one top-1 scoring rule
// (core ScoreTop1) and the training log, which need no training either.
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "graspkit/core/error.h"
#include "graspkit/core/rectangle_metric.h"
#include "graspkit/nets/compare_runs.h"
#include "graspkit/nets/train_log.h"
#include "test_util.h"
#include "error_of.h"

namespace graspkit::nets {
namespace {

using test::ErrorOf;

namespace fs = std::filesystem;
using test::TempDir;

nlohmann::json Protocol(const std::string& pyramid) {
  return {{"data", {{"crops", 6}}},
          {"folds", 2},
          {"split", "image"},
          {"test_ids", {{1, 2, 3}, {4, 5, 6}}},
          {"model", {{"pyramid", pyramid}}}};
}

// protocol.json and, per fold given, foldK.json whose per_image has these IoUs for images 3f+1...
void WriteRun(const fs::path& work, const nlohmann::json& protocol, const std::vector<std::vector<double>>& folds) {
  fs::create_directories(work);
  std::ofstream(ProtocolPath(work)) << protocol.dump();
  for (size_t f = 0; f < folds.size(); ++f) {
    std::vector<ScoredImage> scores;
    for (size_t i = 0; i < folds[f].size(); ++i) {
      const int id = static_cast<int>(3 * f + i + 1);
      scores.push_back({"crops", "pcd010" + std::to_string(id), id, folds[f][i]});
    }
    std::ofstream(FoldResultPath(work, static_cast<int>(f))) << nlohmann::json{{"per_image", PerImageJson(scores)}}.dump();
  }
}

TEST(CompareRuns, PairsByImagePerFoldAndPooled) {
  TempDir dir;
  // Fold 0: A right on 3 (J > 0.25), B on 1; fold 1: A right on 1 (0.32), B on 2.
  WriteRun(dir.path() / "a", Protocol("afpn"), {{0.9, 0.5, 0.3}, {0.32, 0.0, 0.1}});
  WriteRun(dir.path() / "b", Protocol("fpn"), {{0.6, 0.1, 0.2}, {0.8, 0.7, 0.0}});
  const RunComparison c = CompareRuns(dir.path() / "a", dir.path() / "b");
  EXPECT_EQ(c.folds, 2);
  EXPECT_EQ(c.folds_compared, (std::vector<int>{0, 1}));
  ASSERT_EQ(c.protocol_differences.size(), 1u);
  EXPECT_EQ(c.protocol_differences[0].key, "model/pyramid");
  ASSERT_EQ(c.thresholds.size(), kReportedJaccardThresholds.size());
  const ThresholdComparison& t = c.thresholds.at("0.25");
  ASSERT_EQ(t.per_fold.size(), 2u);
  EXPECT_EQ(t.per_fold[0].first, 0);
  EXPECT_EQ(t.per_fold[0].second.n, 3);
  EXPECT_EQ(t.per_fold[0].second.both, 1);
  EXPECT_EQ(t.per_fold[0].second.only_a, 2);
  EXPECT_EQ(t.per_fold[1].second.only_a, 0);
  EXPECT_EQ(t.per_fold[1].second.only_b, 1);  // pcd0104: A 0.32, B 0.8 both right; pcd0105: B only
  EXPECT_EQ(t.per_fold[1].second.both, 1);
  EXPECT_EQ(t.pooled.n, 6);
  EXPECT_NEAR(t.pooled.accuracy_a, 4.0 / 6, 1e-12);
  EXPECT_NEAR(t.pooled.accuracy_b, 3.0 / 6, 1e-12);
  // At 0.35, A's 0.32 and 0.3 are wrong.
  EXPECT_NEAR(c.thresholds.at("0.35").pooled.accuracy_a, 2.0 / 6, 1e-12);
}

TEST(CompareRuns, ComparesOnlyFoldsFinishedInBoth) {
  TempDir dir;
  WriteRun(dir.path() / "a", Protocol("afpn"), {{0.9, 0.5, 0.3}, {0.32, 0.0, 0.1}});
  WriteRun(dir.path() / "b", Protocol("afpn"), {{0.6, 0.1, 0.2}});
  const RunComparison c = CompareRuns(dir.path() / "a", dir.path() / "b");
  EXPECT_EQ(c.folds_compared, (std::vector<int>{0}));
  EXPECT_TRUE(c.protocol_differences.empty());
  EXPECT_EQ(c.thresholds.at("0.25").pooled.n, 3);
}

TEST(CompareRuns, RefusesRunsNotPairable) {
  TempDir dir;
  nlohmann::json other = Protocol("afpn");
  other["test_ids"] = {{1, 2, 4}, {3, 5, 6}};
  WriteRun(dir.path() / "a", Protocol("afpn"), {{0.9, 0.5, 0.3}});
  WriteRun(dir.path() / "b", other, {{0.6, 0.1, 0.2}});
  EXPECT_NE(ErrorOf<DataError>([&] { CompareRuns(dir.path() / "a", dir.path() / "b"); })
                .find("the two runs were not tested on the same images: test_ids/0/2 is 3 in"),
            std::string::npos);
  // No fold finished in both.
  WriteRun(dir.path() / "c", Protocol("afpn"), {});
  EXPECT_NE(ErrorOf<DataError>([&] { CompareRuns(dir.path() / "a", dir.path() / "c"); }).find("no fold is finished in both"),
            std::string::npos);
  // Another image set in a fold.
  WriteRun(dir.path() / "d", Protocol("afpn"), {{0.6, 0.1}});
  EXPECT_NE(ErrorOf<DataError>([&] { CompareRuns(dir.path() / "a", dir.path() / "d"); }).find("is scored in"),
            std::string::npos);
  // An image scored twice.
  fs::create_directories(dir.path() / "e");
  std::ofstream(ProtocolPath(dir.path() / "e")) << Protocol("afpn").dump();
  std::ofstream(FoldResultPath(dir.path() / "e", 0))
      << nlohmann::json{{"per_image", PerImageJson({{"crops", "pcd0101", 1, 0.5}, {"crops", "pcd0101", 1, 0.5}})}}
             .dump();
  EXPECT_NE(ErrorOf<DataError>([&] { CompareRuns(dir.path() / "a", dir.path() / "e"); }).find("crops/pcd0101 is scored twice"),
            std::string::npos);
  // Not a work folder.
  EXPECT_NE(ErrorOf<DataError>([&] { CompareRuns(dir.path() / "a", dir.path()); }).find("has no protocol.json"),
            std::string::npos);
  // A fold file that is a folder is an error, not a fold left out of the comparison.
  fs::create_directories(dir.path() / "f");
  std::ofstream(ProtocolPath(dir.path() / "f")) << Protocol("afpn").dump();
  fs::create_directories(FoldResultPath(dir.path() / "f", 0));
  EXPECT_NE(ErrorOf<DataError>([&] { CompareRuns(dir.path() / "a", dir.path() / "f"); }).find("fold0.json: not a regular file"),
            std::string::npos);
}

// ------------------------------------------------------------------ top-1 rule (core)

TEST(ScoreTop1, OneRuleForMissingPredictionsAndGroundTruth) {
  const std::vector<Grasp> truth = {Grasp{100, 100, 40, 20, 0.0}};
  const std::vector<Grasp> right = {Grasp{100, 100, 40, 20, 0.0}, Grasp{0, 0, 5, 5, 1.0}};
  const std::vector<Grasp> none;
  RectangleMetricAccumulator acc;
  const Top1Score hit = acc.AddTop1(&right, truth);
  EXPECT_TRUE(hit.scored);
  EXPECT_TRUE(hit.predicted);
  EXPECT_NEAR(hit.iou, 1.0, 1e-9);
  const Top1Score absent = acc.AddTop1(nullptr, truth);  // no prediction at all: wrong
  EXPECT_TRUE(absent.scored);
  EXPECT_FALSE(absent.predicted);
  EXPECT_EQ(absent.iou, 0.0);
  const Top1Score empty = acc.AddTop1(&none, truth);  // an empty ranked list: the same rule
  EXPECT_TRUE(empty.scored);
  EXPECT_FALSE(empty.predicted);
  const Top1Score unlabelled = acc.AddTop1(&right, {});  // no ground truth: not scored, counted
  EXPECT_FALSE(unlabelled.scored);
  EXPECT_EQ(acc.images(), 3);
  EXPECT_EQ(acc.unpredicted(), 2);
  EXPECT_EQ(acc.no_ground_truth(), 1);
  EXPECT_NEAR(acc.Accuracy(0.25), 1.0 / 3, 1e-12);
  EXPECT_NEAR(acc.Accuracy(0.40), 1.0 / 3, 1e-12);
}

// ------------------------------------------------------------------ training log

TEST(TrainLog, CsvHasOneRowPerEpochAndEmptyUnmeasuredAccuracy) {
  EpochRecord e1;
  e1.epoch = 1;
  e1.step = 10;
  e1.lr = 0.01;
  e1.loss = {1.5, 0.5, 0.25, 0.5, 0.25};
  e1.wall_s = 2;
  EpochRecord e2 = e1;
  e2.epoch = 2;
  e2.step = 20;
  e2.monitor_images = 8;
  e2.monitor_accuracy = {{"0.25", 0.5}, {"0.30", 0.25}, {"0.35", 0.125}, {"0.40", 0.0}};
  const std::string csv = TrainLogCsv({e1, e2}, "val");
  EXPECT_EQ(csv,
            "epoch,step,lr,loss,rpn_objectness,rpn_box,head_class,head_box,wall_s,monitor_set,monitor_images,"
            "acc_0.25,acc_0.30,acc_0.35,acc_0.40,segmentation,center\n"
            "1,10,0.01,1.5,0.5,0.25,0.5,0.25,2,val,0,,,,,0,0\n"
            "2,20,0.01,1.5,0.5,0.25,0.5,0.25,2,val,8,0.500000,0.250000,0.125000,0.000000,0,0\n");
  const cv::Mat plot = TrainPlot({e1, e2}, "val");
  EXPECT_EQ(plot.cols, 900);
  EXPECT_EQ(plot.rows, 380);
  EXPECT_EQ(plot.type(), CV_8UC3);
  EXPECT_EQ(TrainPlot({}, "train").size(), plot.size());
}

}  // namespace
}  // namespace graspkit::nets
