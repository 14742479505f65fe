// Top-k under the rectangle metric: near-duplicates counted once, the first value the top-1's.
#include "graspkit/core/top_k.h"

#include <gtest/gtest.h>

#include <cmath>

#include "graspkit/core/angles.h"
#include "graspkit/core/rectangle_metric.h"

namespace graspkit {
namespace {

const Grasp kGt{100, 100, 40, 20, 0.0};

TEST(TopK, NearDuplicatesByOverlapOrByCentreAndAngle) {
  const Grasp a{100, 100, 40, 20, 0.0};
  EXPECT_TRUE(IsNearDuplicate(a, a));
  EXPECT_TRUE(IsNearDuplicate({103, 100, 40, 20, DegToRad(5)}, a));  // IoU > 0.5
  // Little overlap (a thin box turned 15°) but the centre 5 px away: within 0.25 w and 20°.
  const Grasp thin{100, 100, 40, 4, 0.0};
  const Grasp turned{104, 103, 40, 4, DegToRad(15)};
  EXPECT_TRUE(IsNearDuplicate(turned, thin));
  // The same centre turned 25°, or 12 px off: distinct.
  EXPECT_FALSE(IsNearDuplicate({100, 100, 40, 4, DegToRad(25)}, thin));
  EXPECT_FALSE(IsNearDuplicate({100, 112, 40, 4, 0.0}, thin));
  EXPECT_FALSE(IsNearDuplicate({std::nan(""), 100, 40, 4, 0.0}, thin));
}

TEST(TopK, DistinctRankingSkipsRepeatsOfKeptCandidates) {
  const std::vector<Grasp> ranked{
      {300, 300, 40, 20, 0.0},  // 0: kept
      {301, 300, 40, 20, 0.0},  // 1: repeats 0
      {100, 100, 40, 20, 0.0},  // 2: kept
      {300, 301, 40, 20, 0.0},  // 3: repeats 0
      {200, 200, 40, 20, 0.0},  // 4: kept
  };
  EXPECT_EQ(DistinctRanking(ranked, 5), (std::vector<int>{0, 2, 4}));
  EXPECT_EQ(DistinctRanking(ranked, 2), (std::vector<int>{0, 2}));
  EXPECT_TRUE(DistinctRanking(ranked, 0).empty());
  EXPECT_THROW(DistinctRanking(ranked, -1), std::invalid_argument);
}

TEST(TopK, ACorrectGraspBelowDuplicatesCountsAtTopThree) {
  // The right grasp is 4th in the raw list but 2nd among the distinct ones.
  const std::vector<Grasp> ranked{{300, 300, 40, 20, 0.0},
                                  {302, 300, 40, 20, 0.0},
                                  {300, 302, 40, 20, 0.0},
                                  {101, 100, 40, 20, 0.0},
                                  {200, 200, 40, 20, 0.0}};
  const auto iou = TopKIoU(ranked, {kGt});
  EXPECT_DOUBLE_EQ(iou[0], BestMatchingIoU(ranked[0], {kGt}));
  EXPECT_DOUBLE_EQ(iou[0], 0.0);
  EXPECT_GT(iou[1], 0.9);
  EXPECT_DOUBLE_EQ(iou[2], iou[1]);
  // Without the suppression (every candidate distinct: IoU > 1 never happens, and no centre is
  // within a vanishing fraction of w) it is 4th: missed at top-3, found at top-5.
  DuplicateParams none;
  none.max_iou = 1.0;
  none.centre_fraction = 1e-9;
  const auto raw = TopKIoU(ranked, {kGt}, none);
  EXPECT_DOUBLE_EQ(raw[1], 0.0);
  EXPECT_GT(raw[2], 0.9);
}

TEST(TopK, ShortAndEmptyListsAndTheTopOne) {
  EXPECT_EQ(TopKIoU({}, {kGt}), (std::array<double, 3>{0, 0, 0}));
  const std::vector<Grasp> one{{101, 100, 40, 20, 0.0}};
  const auto iou = TopKIoU(one, {kGt});
  EXPECT_DOUBLE_EQ(iou[0], BestMatchingIoU(one[0], {kGt}));
  EXPECT_DOUBLE_EQ(iou[2], iou[0]);
  // A non-finite first grasp stays the top-1 (matching nothing), as the metric scores it.
  const std::vector<Grasp> bad_first{{std::nan(""), 0, 1, 1, 0}, {100, 100, 40, 20, 0.0}};
  const auto b = TopKIoU(bad_first, {kGt});
  EXPECT_DOUBLE_EQ(b[0], 0.0);
  EXPECT_DOUBLE_EQ(b[1], 1.0);
}

TEST(TopK, BadParamsThrowNamingTheValue) {
  DuplicateParams p;
  p.max_angle_deg = 120;
  try {
    IsNearDuplicate(kGt, kGt, p);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("120"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace graspkit
