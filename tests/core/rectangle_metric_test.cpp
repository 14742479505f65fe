#include "graspkit/core/rectangle_metric.h"

#include <gtest/gtest.h>

#include "graspkit/core/angles.h"

namespace graspkit {
namespace {

TEST(RectangleMetric, MatchesItself) {
  const Grasp g{100, 100, 40, 20, DegToRad(10)};
  EXPECT_TRUE(IsCorrectGrasp(g, {g}));
}

TEST(RectangleMetric, AngleLimitIsStrictAndModuloPi) {
  const Grasp gt{100, 100, 40, 20, DegToRad(0)};
  Grasp p = gt;
  p.theta = DegToRad(29.9);
  EXPECT_TRUE(IsCorrectGrasp(p, {gt}, {0.0, 30.0}));
  p.theta = DegToRad(30.1);
  EXPECT_FALSE(IsCorrectGrasp(p, {gt}, {0.0, 30.0}));
}

TEST(RectangleMetric, WrapAroundNinetyDegrees) {
  // +85° and −85° are 10° apart modulo 180°: the metric must see them as close.
  const Grasp gt{100, 100, 40, 20, DegToRad(85)};
  Grasp p = gt;
  p.theta = DegToRad(-85);
  EXPECT_TRUE(IsCorrectGrasp(p, {gt}));
  p.theta = DegToRad(-89.9);
  const Grasp gt2{100, 100, 40, 20, DegToRad(89.9)};
  EXPECT_TRUE(IsCorrectGrasp(p, {gt2}));
  // ... while +45° and −45° are 90° apart.
  EXPECT_FALSE(IsCorrectGrasp({100, 100, 40, 20, DegToRad(45)}, {{100, 100, 40, 20, DegToRad(-45)}}));
}

TEST(RectangleMetric, JaccardThresholdIsStrict) {
  const Grasp gt{0, 0, 10, 10, 0};
  const Grasp p{5, 0, 10, 10, 0};  // IoU = 1/3
  EXPECT_TRUE(IsCorrectGrasp(p, {gt}, {0.30, 30}));
  EXPECT_FALSE(IsCorrectGrasp(p, {gt}, {0.35, 30}));
}

TEST(RectangleMetric, AnyGroundTruthSuffices) {
  const Grasp p{0, 0, 10, 10, 0};
  EXPECT_TRUE(IsCorrectGrasp(p, {{200, 200, 10, 10, 0}, {0, 0, 10, 10, DegToRad(5)}}));
  EXPECT_FALSE(IsCorrectGrasp(p, {}));
  EXPECT_FALSE(IsCorrectGrasp({NAN, 0, 10, 10, 0}, {p}));
}

TEST(RectangleMetric, BadThresholdThrows) {
  EXPECT_THROW(IsCorrectGrasp({}, {}, {1.5, 30}), std::invalid_argument);
  EXPECT_THROW(IsCorrectGrasp({}, {}, {0.25, 0}), std::invalid_argument);
}

TEST(RectangleMetric, AccumulatorReportsEveryThreshold) {
  RectangleMetricAccumulator acc;
  const Grasp gt{0, 0, 10, 10, 0};
  const Grasp half{5, 0, 10, 10, 0};  // IoU 1/3: right at 0.25 and 0.30, wrong at 0.35 and 0.40
  EXPECT_NEAR(acc.Add(&gt, {gt}), 1.0, 1e-9);  // each image's best IoU comes back
  EXPECT_NEAR(acc.Add(&half, {gt}), 1.0 / 3.0, 1e-9);
  EXPECT_EQ(acc.Add(nullptr, {gt}), 0.0);
  EXPECT_EQ(acc.images(), 3);
  EXPECT_NEAR(acc.Accuracy(0.25), 2.0 / 3.0, 1e-12);
  EXPECT_NEAR(acc.Accuracy(0.30), 2.0 / 3.0, 1e-12);
  EXPECT_NEAR(acc.Accuracy(0.35), 1.0 / 3.0, 1e-12);
  EXPECT_NEAR(acc.Accuracy(0.40), 1.0 / 3.0, 1e-12);
  const auto table = acc.AccuracyTable();
  ASSERT_EQ(table.size(), 4u);
  EXPECT_NEAR(table.at("0.35"), 1.0 / 3.0, 1e-12);
  EXPECT_THROW(acc.Accuracy(0.5), std::invalid_argument);
}

}  // namespace
}  // namespace graspkit
