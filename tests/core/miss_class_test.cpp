// The miss classes on hand-made rectangles: each class, the order of tests, the reference.
#include "graspkit/core/miss_class.h"

#include <gtest/gtest.h>

#include <cmath>

#include "graspkit/core/angles.h"
#include "graspkit/core/rectangle_metric.h"

namespace graspkit {
namespace {

// One ground-truth rectangle: 40 px opening, 20 px jaws, at 0°.
const Grasp kGt{100, 100, 40, 20, 0.0};

MissAnalysis Analyse(const Grasp& top1, const std::vector<Grasp>& gt) { return ClassifyMiss(&top1, gt); }
MissClass ClassOf(const Grasp& top1, const std::vector<Grasp>& gt = {kGt}) {
  return ClassifyMiss(&top1, gt).miss;
}

TEST(MissClass, NamesRoundTrip) {
  for (MissClass c : kMissClasses) EXPECT_EQ(ParseMissClass(ToString(c)), c);
  EXPECT_EQ(ToString(MissClass::kTooBigW), "too_big_w");
  try {
    ParseMissClass("wrong_palce");
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("\"wrong_palce\""), std::string::npos) << e.what();
  }
}

TEST(MissClass, NoGraspComesFirst) {
  const MissAnalysis a = ClassifyMiss(nullptr, {Grasp{0, 0, 0, 0, std::nan("")}, kGt});
  EXPECT_EQ(a.miss, MissClass::kNoGrasp);
  EXPECT_EQ(a.reference, 1);  // the first finite rectangle
  const Grasp nan{std::nan(""), 0, 10, 10, 0};
  EXPECT_EQ(ClassOf(nan), MissClass::kNoGrasp);
}

TEST(MissClass, HitWhenTheMetricIsMet) {
  const std::vector<Grasp> gt{{300, 300, 40, 20, 0.0}, kGt};
  const Grasp p{102, 101, 42, 19, DegToRad(5)};
  const MissAnalysis a = ClassifyMiss(&p, gt);
  EXPECT_EQ(a.miss, MissClass::kHit);
  EXPECT_EQ(a.reference, 1);
  EXPECT_DOUBLE_EQ(a.iou, BestMatchingIoU(p, gt));
  EXPECT_NEAR(a.centre_distance_px, std::hypot(2, 1), 1e-12);
  EXPECT_NEAR(a.angle_error_deg, 5, 1e-9);
  EXPECT_NEAR(a.w_ratio, 42.0 / 40.0, 1e-12);
  // The threshold is the params': the same grasp misses at J > 0.99.
  MissParams strict;
  strict.jaccard_threshold = 0.99;
  EXPECT_NE(ClassifyMiss(&p, gt, strict).miss, MissClass::kHit);
}

TEST(MissClass, WrongPlaceWhenNoCentreIsWithinHalfTheOpening) {
  // 21 px off along the jaws of a 40 px opening: beyond w/2; the right angle and size do not help.
  EXPECT_EQ(ClassOf({100, 121, 40, 20, 0.0}), MissClass::kWrongPlace);
  // 21 px along the opening (IoU 19/61 = 0.31 > 0.25) is a hit: the metric is tested first.
  EXPECT_EQ(ClassOf({121, 100, 40, 20, 0.0}), MissClass::kHit);
  // The reference is the nearest centre.
  const MissAnalysis a = Analyse(Grasp{200, 100, 40, 20, 0.0}, {kGt, {260, 200, 40, 20, 0.0}});
  EXPECT_EQ(a.miss, MissClass::kWrongPlace);
  EXPECT_EQ(a.reference, 0);
  EXPECT_NEAR(a.centre_distance_px, 100, 1e-12);
  // The place fraction is a parameter.
  MissParams wide;
  wide.place_fraction = 1.0;
  const Grasp p{121, 100, 40, 20, DegToRad(60)};
  EXPECT_EQ(ClassifyMiss(&p, {kGt}).miss, MissClass::kWrongPlace);
  EXPECT_NE(ClassifyMiss(&p, {kGt}, wide).miss, MissClass::kWrongPlace);
}

TEST(MissClass, AngleBinWhenTurningToTheGroundTruthWouldMatch) {
  // Right place and size, 40° off: beyond the 30° limit.
  EXPECT_EQ(ClassOf({100, 100, 40, 20, DegToRad(40)}), MissClass::kAngleBin);
  // 90° off (the worst) still counts: turned, it is the ground truth.
  const MissAnalysis a = Analyse(Grasp{100, 100, 40, 20, DegToRad(-90)}, {kGt});
  EXPECT_EQ(a.miss, MissClass::kAngleBin);
  EXPECT_EQ(a.reference, 0);
  EXPECT_NEAR(a.angle_error_deg, 90, 1e-9);
  // Within the limit but enough to spoil a thin box's overlap: 80 x 6 at 25° vs 0°.
  const Grasp thin_gt{100, 100, 80, 6, 0.0};
  const Grasp thin{100, 100, 80, 6, DegToRad(25)};
  ASSERT_LE(BestMatchingIoU(thin, {thin_gt}), 0.25);
  EXPECT_EQ(ClassOf(thin, {thin_gt}), MissClass::kAngleBin);
}

TEST(MissClass, SizeClassesNameTheDominantSide) {
  // Right place and angle, one side off: 170 / 40 px gives IoU 0.235, resized it is the ground truth.
  EXPECT_EQ(ClassOf({100, 100, 170, 20, 0.0}), MissClass::kTooBigW);
  EXPECT_EQ(ClassOf({100, 100, 8, 20, 0.0}), MissClass::kTooSmallW);
  EXPECT_EQ(ClassOf({100, 100, 40, 90, 0.0}), MissClass::kTooBigH);
  EXPECT_EQ(ClassOf({100, 100, 40, 4, 0.0}), MissClass::kTooSmallH);
  // Both off: the larger log ratio names it (w 2x, h 1/3).
  const MissAnalysis a = Analyse(Grasp{100, 100, 80, 6, DegToRad(5)}, {kGt});
  EXPECT_EQ(a.miss, MissClass::kTooSmallH);
  EXPECT_NEAR(a.w_ratio, 2.0, 1e-12);
  EXPECT_NEAR(a.h_ratio, 0.3, 1e-12);
}

TEST(MissClass, AngleIsTestedBeforeSize) {
  // 45° off and twice as wide: the turned box overlaps 0.5 > 0.25, so the angle names it.
  EXPECT_EQ(ClassOf({100, 100, 80, 20, DegToRad(45)}), MissClass::kAngleBin);
  // 45° off and five times as wide: turning alone gives 0.2, resizing is refused beyond 30°.
  EXPECT_EQ(ClassOf({100, 100, 200, 20, DegToRad(45)}), MissClass::kOther);
}

TEST(MissClass, OtherWhenNeitherCorrectionExplainsIt) {
  // Close (the centre 18 px off along the jaws, within w/2 = 20) but no overlap worth the name:
  // neither turning nor resizing moves the centre.
  const MissAnalysis a = Analyse(Grasp{100, 118, 40, 20, 0.0}, {kGt});
  EXPECT_EQ(a.miss, MissClass::kOther);
  EXPECT_EQ(a.reference, 0);
}

TEST(MissClass, EveryGraspGetsExactlyOneClass) {
  // A sweep of offsets, angles and sizes: each classification is one of the classes, a hit exactly
  // when the metric says so, and a miss that is not wrong_place has a close reference.
  for (double dx : {0.0, 10.0, 19.0, 30.0}) {
    for (double deg : {0.0, 20.0, 35.0, 80.0}) {
      for (double s : {0.2, 1.0, 3.0}) {
        const Grasp p{100 + dx, 100 + dx / 2, 40 * s, 20 / s, DegToRad(deg)};
        const MissAnalysis a = ClassifyMiss(&p, {kGt});
        EXPECT_EQ(a.miss == MissClass::kHit, IsCorrectGrasp(p, {kGt})) << ToString(p);
        if (a.miss != MissClass::kWrongPlace && a.miss != MissClass::kHit) {
          ASSERT_EQ(a.reference, 0);
          EXPECT_LE(a.centre_distance_px, 20.0);
        }
      }
    }
  }
}

TEST(MissClass, BadParamsThrowNamingTheValue) {
  MissParams p;
  p.place_fraction = -1;
  try {
    ClassifyMiss(nullptr, {kGt}, p);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("-1"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace graspkit
