#include "graspkit/data/dataset_stats.h"

#include <gtest/gtest.h>

#include <fstream>

#include <nlohmann/json.hpp>

#include "test_util.h"

namespace graspkit {
namespace {

using test::TempDir;
using test::WriteSample;

TEST(CornellStats, CountsRectanglesDepthAndNan) {
  TempDir tmp;
  WriteSample(tmp.path(), 101, /*full=*/true);   // depth, 2 positives (w 20, h 6 and 4), 1 negative
  WriteSample(tmp.path(), 102, /*full=*/false);  // no depth, the same 2 positives
  std::ofstream(tmp.path() / "pcd0102cpos.txt", std::ios::app) << "NaN NaN\nNaN NaN\nNaN NaN\nNaN NaN\n";
  const CornellStats s = ComputeCornellStats(ScanCornell(tmp.path()));
  EXPECT_EQ(s.images, 2);
  EXPECT_EQ(s.with_depth, 1);
  EXPECT_EQ(s.positive, 4);
  EXPECT_EQ(s.negative, 1);
  EXPECT_EQ(s.skipped_nan, 1);
  EXPECT_EQ(s.positives_per_image.count, 2);
  EXPECT_DOUBLE_EQ(s.positives_per_image.max, 2.0);
  EXPECT_EQ(s.w_px.count, 4);
  EXPECT_DOUBLE_EQ(s.w_px.min, 20.0);
  EXPECT_DOUBLE_EQ(s.w_px.max, 20.0);
  EXPECT_DOUBLE_EQ(s.h_px.min, 4.0);
  EXPECT_DOUBLE_EQ(s.h_px.mean, 5.0);
  EXPECT_DOUBLE_EQ(s.h_px.median, 5.0);
  EXPECT_DOUBLE_EQ(s.h_px.max, 6.0);
  // One rectangle along x (0 deg), one along y (90 deg, either sign), in each image.
  EXPECT_NEAR(s.theta_deg.min + s.theta_deg.max, s.theta_deg.min < 0 ? -90.0 : 90.0, 1e-9);
}

TEST(CornellStats, NoPositivesGivesEmptySummaries) {
  TempDir tmp;
  WriteSample(tmp.path(), 7, /*full=*/false);
  std::ofstream(tmp.path() / "pcd0007cpos.txt", std::ios::trunc);  // no rectangle
  const CornellStats s = ComputeCornellStats(ScanCornell(tmp.path()));
  EXPECT_EQ(s.images, 1);
  EXPECT_EQ(s.positive, 0);
  EXPECT_EQ(s.positives_per_image.count, 1);
  EXPECT_DOUBLE_EQ(s.positives_per_image.max, 0.0);
  EXPECT_EQ(s.w_px.count, 0);
  EXPECT_EQ(s.theta_deg.count, 0);
}

TEST(ScoreReport, CountsTheUnpredictedAndTheThresholds) {
  RectangleMetricAccumulator acc;
  acc.Add(nullptr, std::vector<Grasp>{});  // no prediction: scored wrong
  const nlohmann::json j = ScoreReportJson(acc);
  EXPECT_EQ(j["images"], 1);
  EXPECT_EQ(j["unpredicted"], 1);
  EXPECT_EQ(j["skipped_no_ground_truth"], 0);
  EXPECT_DOUBLE_EQ(j["accuracy"]["0.25"].get<double>(), 0.0);
  const std::string text = FormatScoreReport(acc);
  EXPECT_EQ(text.rfind("images scored: 1 (1 of them without a prediction, counted wrong; 0 without", 0), 0u) << text;
  EXPECT_NE(text.find("0.25       0.0000\n"), std::string::npos) << text;
}

TEST(ScoreReport, CountsThePredictedGrasps) {
  std::map<std::string, std::vector<Grasp>> pred{{"a", {Grasp{}, Grasp{}}}, {"b", {}}, {"c", {Grasp{}}}};
  EXPECT_EQ(CountGrasps(pred), 3u);
}

TEST(CornellStats, EmptyInputIsAllZero) {
  const CornellStats s = ComputeCornellStats({});
  EXPECT_EQ(s.images, 0);
  EXPECT_EQ(s.positives_per_image.count, 0);
}

}  // namespace
}  // namespace graspkit
