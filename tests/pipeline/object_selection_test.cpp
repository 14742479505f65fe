// Stage 2 in the pipeline (SPEC §3-§4, issue 12): objects from the predicted mask, the grasp on
// each object's mask, eq 11's fusion with the object box, the variants measured against it, and
// background suppression — with a detector double that returns stage-2 outputs of the test's own.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <stdexcept>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "error_of.h"
#include "graspkit/core/angles.h"
#include "graspkit/core/error.h"
#include "graspkit/nets/letterbox.h"
#include "graspkit/pipeline/grasp_pipeline.h"
#include "graspkit/pipeline/object_report.h"
#include "graspkit/vision/synthetic_scene.h"

namespace graspkit {
namespace {

// DetectAll gives what the test says; the last image it saw is kept (background suppression).
class Stage2Detector : public nets::GraspDetector {
 public:
  explicit Stage2Detector(nets::DetectionOutput out, cv::Mat* seen = nullptr) : out_(std::move(out)), seen_(seen) {}
  std::vector<Grasp> DetectTimed(const cv::Mat& bgr, nets::DetectionTiming* timing) override {
    return DetectAll(bgr, timing).grasps;
  }
  nets::DetectionOutput DetectAll(const cv::Mat& bgr, nets::DetectionTiming* timing) override {
    if (timing) *timing = {1.0, 2.0};
    if (seen_) *seen_ = bgr.clone();
    return out_;
  }
  bool HasSegmentation() const override { return !out_.object_probability.empty(); }
  bool HasObjectBoxes() const override { return !out_.object_boxes.empty(); }
  std::string Describe() const override { return "stage-2 double"; }
  const nets::ModelConfig& config() const override { return config_; }  // 18 bins: T = 10°

 private:
  nets::DetectionOutput out_;
  cv::Mat* seen_;
  nets::ModelConfig config_;
};

constexpr int kW = 640, kH = 480;

// Object probability: 0.9 on each rectangle, 0.1 elsewhere.
cv::Mat Probability(const std::vector<cv::Rect>& objects) {
  cv::Mat p(kH, kW, CV_32FC1, cv::Scalar(0.1));
  for (const cv::Rect& r : objects) p(r).setTo(0.9);
  return p;
}

Grasp At(double x, double y, double theta_deg, double score, double w = 40, double h = 15) {
  return Grasp{x, y, w, h, DegToRad(theta_deg), score};
}

// A box of long side `len` (w) and short side `wid` (h) whose closing direction (FineAngleDeg, the
// short side) is `closing_deg`.
RotatedBox BoxClosingAt(double x, double y, double len, double wid, double closing_deg, double score = 0.8) {
  return RotatedBox{x, y, len, wid, WrapHalfPi(DegToRad(closing_deg - 90.0)), score};
}

// A bar of `len` × `wid` px centred on (cx, cy), its long axis at `axis_deg` counter-clockwise on
// screen (direction (cos, −sin) in image pixels): closing at axis_deg + 90°.
struct TiltedBar {
  double cx, cy, len, wid, axis_deg;
  Eigen::Vector2d Along() const { return {std::cos(DegToRad(axis_deg)), -std::sin(DegToRad(axis_deg))}; }
  Eigen::Vector2d Across() const { return {-Along().y(), Along().x()}; }
  double AlongOf(double u, double v) const { return (u - cx) * Along().x() + (v - cy) * Along().y(); }
  double AcrossOf(double u, double v) const { return (u - cx) * Across().x() + (v - cy) * Across().y(); }
  bool Contains(double u, double v) const {
    return std::abs(AlongOf(u, v)) <= 0.5 * len && std::abs(AcrossOf(u, v)) <= 0.5 * wid;
  }
  double ClosingDeg() const { return RadToDeg(WrapHalfPi(DegToRad(axis_deg + 90.0))); }
  // The point `along` px along the axis and `across` px off it.
  Eigen::Vector2d At(double along, double across) const {
    return Eigen::Vector2d(cx, cy) + along * Along() + across * Across();
  }
  // `value` on the pixels whose centres lie on the bar, `background` elsewhere.
  template <typename T>
  cv::Mat Paint(int type, T value, T background) const {
    cv::Mat m(kH, kW, type, cv::Scalar(background));
    for (int row = 0; row < kH; ++row) {
      for (int col = 0; col < kW; ++col) {
        if (Contains(col, row)) m.at<T>(row, col) = value;
      }
    }
    return m;
  }
};

class Stage2 : public ::testing::Test {
 protected:
  void SetUp() override { input_.bgr = cv::Mat(kH, kW, CV_8UC3, cv::Scalar(200, 200, 200)); }
  PipelineResult Run(nets::DetectionOutput out) {
    GraspPipeline pipeline(std::make_unique<Stage2Detector>(std::move(out), &seen_), params_);
    return pipeline.Run(input_);
  }
  // The demo's box on a table as the input, with its depth, camera and hand-eye.
  SyntheticScene UseSyntheticScene() {
    SyntheticScene scene = MakeSyntheticScene();
    input_.bgr = scene.rgb;
    input_.depth = scene.depth.clone();
    input_.camera = scene.camera;
    input_.X_BC = scene.X_BC;
    return scene;
  }
  PipelineInput input_;
  PipelineParams params_;
  cv::Mat seen_;
};

TEST_F(Stage2, EachPredictedInstanceTakesTheBestGraspOnItsMaskNeverOneOffEveryMask) {
  nets::DetectionOutput out;
  // A: 120×60 at (100, 100); B: 60×100 at (400, 300); a 6×6 speck below the minimum area.
  out.object_probability = Probability({{100, 100, 120, 60}, {400, 300, 60, 100}, {20, 400, 6, 6}});
  const Grasp off = At(300, 50, 0, 0.99), off_near = At(98, 98, 0, 0.95), speck = At(23, 403, 0, 0.9);
  const Grasp a_best = At(130, 120, 30, 0.7), a_other = At(180, 140, 0, 0.5), b = At(430, 350, -20, 0.4);
  out.grasps = {off, off_near, speck, a_best, a_other, b};
  const PipelineResult r = Run(out);
  ASSERT_EQ(r.objects.size(), 2u);
  EXPECT_EQ(r.objects[0].label, 1);  // the larger instance first
  EXPECT_DOUBLE_EQ(r.objects[0].grasp->score, 0.7);
  EXPECT_NEAR(r.objects[0].mask_area_px, 120 * 60, 8);
  EXPECT_EQ(r.objects[1].label, 2);
  EXPECT_DOUBLE_EQ(r.objects[1].grasp->score, 0.4);
  EXPECT_NEAR(r.objects[1].mask_area_px, 60 * 100, 8);
  for (const ObjectGrasp& o : r.objects) {
    EXPECT_EQ(o.status, ObjectStatus::kImageOnly) << o.reason;
    EXPECT_FALSE(o.theta2_deg.has_value());  // no R-CenterNet head
    EXPECT_FALSE(o.fused);
    EXPECT_DOUBLE_EQ(o.theta_deg, o.theta1_deg);
  }
  EXPECT_EQ(r.object_labels.type(), CV_32SC1);
  EXPECT_EQ(r.ranked.size(), 6u);
  // Stage 1 alone ignores the masks: the best grasp of the image, one object.
  params_.variant = GraspVariant::kStage1;
  const PipelineResult s1 = Run(out);
  ASSERT_EQ(s1.objects.size(), 1u);
  EXPECT_EQ(s1.objects[0].label, 0);
  EXPECT_DOUBLE_EQ(s1.objects[0].grasp->score, 0.99);
  EXPECT_TRUE(s1.object_labels.empty());
}

// Two objects side by side whose masks touch (one connected component), each with its
// R-CenterNet box: the component is split between the boxes, so each gets a grasp.
TEST_F(Stage2, TouchingObjectsAreSplitByTheirBoxCentres) {
  nets::DetectionOutput d;
  // Two bars, 200x40 px, one above the other, joined by a 20 px bridge of object pixels.
  d.object_probability = Probability({cv::Rect(100, 100, 200, 40), cv::Rect(100, 160, 200, 40),
                                      cv::Rect(190, 140, 20, 20)});
  d.object_boxes = {RotatedBox{200, 120, 200, 40, 0.0, 0.9}, RotatedBox{200, 180, 200, 40, 0.0, 0.8}};
  d.grasps = {At(150, 120, 90, 0.9), At(250, 118, 90, 0.8), At(150, 181, 90, 0.7)};
  PipelineResult r = Run(d);
  ASSERT_EQ(r.objects.size(), 2u);
  std::vector<double> rows;
  for (const ObjectGrasp& o : r.objects) {
    ASSERT_TRUE(o.grasp.has_value());
    rows.push_back(o.grasp->y);
    EXPECT_NEAR(o.mask_area_px, 200 * 40 + 200, 400);
  }
  std::sort(rows.begin(), rows.end());
  EXPECT_DOUBLE_EQ(rows[0], 120);  // the best grasp on the upper bar
  EXPECT_DOUBLE_EQ(rows[1], 181);

  // Without the split: one object, one grasp.
  params_.split_by_boxes = false;
  EXPECT_EQ(Run(d).objects.size(), 1u);

  // One box, or a box off every instance: nothing is split.
  const cv::Mat labels = ObjectLabelsFromProbability(d.object_probability, params_);
  double n = 0;
  cv::minMaxLoc(SplitInstancesByBoxes(labels, {d.object_boxes[0]}), nullptr, &n);
  EXPECT_EQ(n, 1);
  cv::minMaxLoc(SplitInstancesByBoxes(labels, {d.object_boxes[0], RotatedBox{600, 400, 30, 10, 0, 0.9}}), nullptr, &n);
  EXPECT_EQ(n, 1);
  EXPECT_THROW(SplitInstancesByBoxes(cv::Mat(4, 4, CV_8UC1, cv::Scalar(1)), {}), std::invalid_argument);
}

// One elongated object whose centre heatmap peaked twice (the simulator's banana and hammer): the
// two overlapping boxes are one object, not two; side-by-side objects keep a box each.
TEST_F(Stage2, OverlappingObjectBoxesAreOneObject) {
  nets::DetectionOutput d;
  d.object_probability = Probability({cv::Rect(100, 100, 240, 40)});
  d.object_boxes = {RotatedBox{190, 120, 180, 40, 0.0, 0.8}, RotatedBox{250, 122, 170, 44, DegToRad(4), 0.9}};
  d.grasps = {At(150, 120, 90, 0.9), At(300, 120, 90, 0.8)};
  PipelineResult r = Run(d);
  ASSERT_EQ(r.objects.size(), 1u);
  ASSERT_TRUE(r.objects[0].grasp.has_value());
  EXPECT_DOUBLE_EQ(r.objects[0].grasp->x, 150);
  ASSERT_EQ(r.object_boxes.size(), 1u);
  EXPECT_EQ(r.object_boxes[0].score, 0.9);  // the better box stays
  // Keeping every box splits the bar between them, as before.
  params_.object_box_nms_iou = 1.0;
  EXPECT_EQ(Run(d).objects.size(), 2u);

  const std::vector<RotatedBox> apart = {RotatedBox{100, 100, 80, 20, 0.0, 0.5}, RotatedBox{100, 140, 80, 20, 0.0, 0.7},
                                         RotatedBox{std::nan(""), 1, 1, 1, 0, 0.9}, RotatedBox{5, 5, 0, 4, 0, 0.9}};
  const std::vector<RotatedBox> kept = SuppressOverlappingBoxes(apart, 0.3);
  ASSERT_EQ(kept.size(), 2u);  // side by side: both; the non-finite and the empty box: dropped
  EXPECT_EQ(kept[0].score, 0.7);
  EXPECT_EQ(SuppressOverlappingBoxes({apart[0], apart[0]}, 0.3).size(), 1u);
  EXPECT_EQ(SuppressOverlappingBoxes({apart[0], apart[0]}, 1.0).size(), 2u);
  EXPECT_NE(test::ErrorOf<std::invalid_argument>([&] { SuppressOverlappingBoxes(apart, 1.5); }).find("got 1.5"),
            std::string::npos);
  params_.object_box_nms_iou = -0.1;
  EXPECT_THROW(params_.Validate(), std::invalid_argument);
}

// The simulation's fused list (FuseRankedGrasps) and the selection's fused grasp take the same
// box for the same object, even where another object's box also contains the grasp centre.
TEST_F(Stage2, RankedFusionUsesTheSelectionsBoxForEachObject) {
  nets::DetectionOutput d;
  d.object_probability = Probability({cv::Rect(100, 100, 200, 40), cv::Rect(400, 300, 40, 120)});
  // A large box from the second object that also covers the first's grasp, ranked first, and the
  // first object's own box: a closing angle of 95° (5° from stage 1's 90°, within T = 10°).
  d.object_boxes = {BoxClosingAt(300, 200, 400, 300, 45.0, 0.95), BoxClosingAt(200, 120, 200, 40, 95.0, 0.9)};
  d.object_boxes[0].x = 420;
  d.object_boxes[0].y = 360;
  d.grasps = {At(200, 118, 90, 0.9), At(420, 350, 0, 0.8), At(600, 20, 30, 0.1)};
  const cv::Mat labels = ObjectLabelsFromProbability(d.object_probability, params_);
  const std::vector<Grasp> fused = FuseRankedGrasps(d, labels, 10.0);
  ASSERT_EQ(fused.size(), 3u);
  EXPECT_NEAR(AngleDifferenceMod180Deg(RadToDeg(fused[0].theta), 95.0), 0.0, 1e-9);
  EXPECT_DOUBLE_EQ(fused[0].x, 200);
  EXPECT_DOUBLE_EQ(fused[0].score, 0.9);
  params_.split_by_boxes = false;
  params_.variant = GraspVariant::kFused;
  const std::vector<ObjectGrasp> objects = SelectObjectGrasps(d, labels, params_, 10.0);
  bool matched = false;
  for (const ObjectGrasp& o : objects) {
    if (o.grasp && o.grasp->x == 200) {
      EXPECT_DOUBLE_EQ(o.grasp->theta, fused[0].theta);
      matched = true;
    }
  }
  EXPECT_TRUE(matched);
  EXPECT_DOUBLE_EQ(fused[2].theta, d.grasps[2].theta);  // off every object and box: θ1 kept
  EXPECT_THROW(FuseRankedGrasps(d, labels, -1.0), std::invalid_argument);
}

TEST_F(Stage2, AnInstanceWithoutAGraspOnItIsNoGraspAndTheOthersGoOn) {
  nets::DetectionOutput out;
  out.object_probability = Probability({{100, 100, 120, 60}, {400, 300, 60, 100}});
  out.grasps = {At(300, 50, 0, 0.99), At(430, 350, 0, 0.4)};
  const PipelineResult r = Run(out);
  ASSERT_EQ(r.objects.size(), 2u);
  EXPECT_EQ(r.objects[0].status, ObjectStatus::kNoGrasp);
  EXPECT_EQ(r.objects[0].reason, "the detector found no grasp centred on object 1");
  EXPECT_FALSE(r.objects[0].grasp.has_value());
  EXPECT_EQ(r.objects[1].status, ObjectStatus::kImageOnly);
  // A mask with no instance above the minimum area: the whole image is one object, as without it.
  out.object_probability = Probability({{20, 400, 6, 6}});
  const PipelineResult none = Run(out);
  ASSERT_EQ(none.objects.size(), 1u);
  EXPECT_DOUBLE_EQ(none.objects[0].grasp->score, 0.99);
}

TEST_F(Stage2, FusionTakesTheBoxAngleWhenItAgreesWithinOneBin) {
  nets::DetectionOutput out;
  out.object_probability = Probability({{100, 100, 160, 60}});  // centre (180, 130)
  out.grasps = {At(175, 128, 10, 0.8)};                          // θ1 = 10° (a bin centre)
  out.object_boxes = {BoxClosingAt(180, 130, 160, 60, 13.0)};    // θ2 = 13°: |Δ| = 3° ≤ T = 10°
  const PipelineResult r = Run(out);
  ASSERT_EQ(r.objects.size(), 1u);
  const ObjectGrasp& o = r.objects[0];
  ASSERT_TRUE(o.box.has_value());
  EXPECT_DOUBLE_EQ(o.box->score, 0.8);
  EXPECT_NEAR(o.theta1_deg, 10.0, 1e-9);
  ASSERT_TRUE(o.theta2_deg.has_value());
  EXPECT_NEAR(*o.theta2_deg, 13.0, 1e-9);
  EXPECT_TRUE(o.fused);
  EXPECT_NEAR(o.theta_deg, 13.0, 1e-9);
  EXPECT_NEAR(RadToDeg(o.grasp->theta), 13.0, 1e-9);  // the grasp planned has the fused angle
  EXPECT_NEAR(RadToDeg(o.stage1_grasp->theta), 10.0, 1e-9);
  EXPECT_DOUBLE_EQ(o.grasp->x, 175);  // centre and sizes are stage 1's
  EXPECT_DOUBLE_EQ(o.grasp->w, 40);
  // Across the ±90° wrap: θ1 = −85°, θ2 = 88° differ by 7° modulo 180°.
  out.grasps = {At(175, 128, -85, 0.8)};
  out.object_boxes = {BoxClosingAt(180, 130, 160, 60, 88.0)};
  const ObjectGrasp wrap = Run(out).objects[0];
  EXPECT_TRUE(wrap.fused);
  EXPECT_NEAR(wrap.theta_deg, 88.0, 1e-9);
  // kSelected keeps θ1 and still reports θ2.
  params_.variant = GraspVariant::kSelected;
  const ObjectGrasp sel = Run(out).objects[0];
  EXPECT_FALSE(sel.fused);
  EXPECT_NEAR(sel.theta_deg, -85.0, 1e-9);
  EXPECT_TRUE(sel.theta2_deg.has_value());
}

TEST_F(Stage2, NoFusionWhenTheAnglesDisagreeOrTheCentreIsOutsideTheBox) {
  nets::DetectionOutput out;
  out.object_probability = Probability({{100, 100, 160, 60}});
  out.grasps = {At(175, 128, 10, 0.8)};
  out.object_boxes = {BoxClosingAt(180, 130, 160, 60, 50.0)};  // 40° apart
  ObjectGrasp o = Run(out).objects[0];
  EXPECT_FALSE(o.fused);
  EXPECT_NEAR(o.theta_deg, 10.0, 1e-9);
  EXPECT_NEAR(*o.theta2_deg, 50.0, 1e-9);
  EXPECT_NEAR(RadToDeg(o.grasp->theta), 10.0, 1e-9);
  // The angles agree but the box (centred on the mask) does not hold the grasp centre.
  out.grasps = {At(110, 110, 10, 0.8)};
  out.object_boxes = {BoxClosingAt(200, 130, 40, 20, 12.0)};
  o = Run(out).objects[0];
  ASSERT_TRUE(o.box.has_value());
  EXPECT_FALSE(o.fused);
  EXPECT_NEAR(o.theta_deg, 10.0, 1e-9);
}

TEST_F(Stage2, EachInstanceGetsTheBoxCentredOnItElseTheOneOverlappingItMost) {
  nets::DetectionOutput out;
  out.object_probability = Probability({{100, 100, 160, 60}, {400, 300, 60, 100}});
  out.grasps = {At(175, 128, 10, 0.8), At(430, 350, 80, 0.6)};
  // Ranked boxes: one centred on B, one whose centre is off A but which overlaps A, one far away.
  out.object_boxes = {BoxClosingAt(430, 350, 100, 60, 85.0, 0.9), BoxClosingAt(180, 95, 160, 60, 12.0, 0.7),
                      BoxClosingAt(600, 40, 20, 10, 0.0, 0.95)};
  const PipelineResult r = Run(out);
  ASSERT_EQ(r.objects.size(), 2u);
  ASSERT_TRUE(r.objects[0].box.has_value());
  EXPECT_DOUBLE_EQ(r.objects[0].box->score, 0.7);
  ASSERT_TRUE(r.objects[1].box.has_value());
  EXPECT_DOUBLE_EQ(r.objects[1].box->score, 0.9);
  EXPECT_TRUE(r.objects[1].fused);  // 80° vs 85°
  EXPECT_EQ(r.object_boxes.size(), 3u);
}

// kRefined (past the paper): θ3 from the mask's second moments replaces the angle within T and
// the grasp moves to the middle of the object's chord; kFused on the same input leaves both alone.
TEST_F(Stage2, TheRefinedVariantTakesTheMasksAxisAndCentresTheGraspOnItsChord) {
  // Up-right at +25° on screen: closing at −65°. The best grasp on it is 8 px off the axis, 30 px
  // along it, at the bin angle −60° (5° off, within T = 10°).
  const TiltedBar bar{320, 240, 240, 36, 25.0};
  ASSERT_NEAR(bar.ClosingDeg(), -65.0, 1e-9);
  const cv::Mat labels = bar.Paint<std::int32_t>(CV_32SC1, 7, 0);
  const Eigen::Vector2d p = bar.At(30, 8), q = bar.At(-50, -4);
  nets::DetectionOutput d;
  d.grasps = {At(40, 40, 0, 0.99), At(p.x(), p.y(), -60, 0.9, 70), At(q.x(), q.y(), -70, 0.5, 70)};
  const Grasp& g = d.grasps[1];

  params_.variant = GraspVariant::kFused;
  const std::vector<ObjectGrasp> fused = SelectObjectGrasps(d, labels, params_, 10.0);
  ASSERT_EQ(fused.size(), 1u);
  const ObjectGrasp& f = fused[0];
  EXPECT_EQ(f.label, 7);
  ASSERT_TRUE(f.grasp.has_value());
  EXPECT_FALSE(f.fused);  // no R-CenterNet head: θ1 stays
  EXPECT_NEAR(f.theta1_deg, -60.0, 1e-9);
  EXPECT_NEAR(f.theta_deg, -60.0, 1e-9);
  EXPECT_FALSE(f.theta3_deg.has_value());
  EXPECT_FALSE(f.refined);
  EXPECT_DOUBLE_EQ(f.grasp->x, g.x);
  EXPECT_DOUBLE_EQ(f.grasp->y, g.y);
  EXPECT_DOUBLE_EQ(f.grasp->theta, g.theta);

  params_.variant = GraspVariant::kRefined;
  const std::vector<ObjectGrasp> refined = SelectObjectGrasps(d, labels, params_, 10.0);
  ASSERT_EQ(refined.size(), 1u);
  const ObjectGrasp& r = refined[0];
  EXPECT_EQ(r.label, 7);
  EXPECT_EQ(r.status, ObjectStatus::kImageOnly) << r.reason;
  ASSERT_TRUE(r.grasp.has_value());
  ASSERT_TRUE(r.theta3_deg.has_value());
  EXPECT_NEAR(*r.theta3_deg, -65.0, 0.5);
  EXPECT_TRUE(r.refined);
  EXPECT_FALSE(r.fused);
  EXPECT_FALSE(r.theta2_deg.has_value());
  EXPECT_NEAR(r.theta1_deg, -60.0, 1e-9);  // θ1 and the stage-1 grasp are still reported
  ASSERT_TRUE(r.stage1_grasp.has_value());
  EXPECT_DOUBLE_EQ(r.stage1_grasp->x, g.x);
  EXPECT_DOUBLE_EQ(r.stage1_grasp->theta, g.theta);
  EXPECT_NEAR(r.theta_deg, *r.theta3_deg, 1e-9);
  EXPECT_NEAR(RadToDeg(r.grasp->theta), *r.theta3_deg, 1e-9);
  // Centred on the chord: on the bar's axis, in the same place along it.
  EXPECT_NEAR(bar.AcrossOf(r.grasp->x, r.grasp->y), 0.0, 0.5);
  EXPECT_NEAR(bar.AlongOf(r.grasp->x, r.grasp->y), 30.0, 0.2);
  EXPECT_DOUBLE_EQ(r.grasp->w, g.w);
  EXPECT_DOUBLE_EQ(r.grasp->h, g.h);
  EXPECT_DOUBLE_EQ(r.grasp->score, 0.9);
  // The report carries θ3 and whether it was taken.
  const nlohmann::json j = ObjectGraspToJson(r);
  EXPECT_NEAR(j["theta3_deg"].get<double>(), *r.theta3_deg, 1e-9);
  EXPECT_TRUE(j["refined"].get<bool>());
  EXPECT_NEAR(j["theta_deg"].get<double>(), *r.theta3_deg, 1e-9);
  const nlohmann::json jf = ObjectGraspToJson(f);
  EXPECT_TRUE(jf["theta3_deg"].is_null());
  EXPECT_FALSE(jf["refined"].get<bool>());

  // 25° off the axis: the angle is kept, θ3 still reported, the grasp still centred.
  d.grasps[1] = At(p.x(), p.y(), -40, 0.9, 70);
  const ObjectGrasp kept = SelectObjectGrasps(d, labels, params_, 10.0)[0];
  ASSERT_TRUE(kept.theta3_deg.has_value());
  EXPECT_NEAR(*kept.theta3_deg, -65.0, 0.5);
  EXPECT_FALSE(kept.refined);
  EXPECT_NEAR(kept.theta_deg, -40.0, 1e-9);
  EXPECT_NEAR(RadToDeg(kept.grasp->theta), -40.0, 1e-9);
  EXPECT_NEAR(bar.AcrossOf(kept.grasp->x, kept.grasp->y), 0.0, 0.5);
}

// Through the pipeline: the predicted mask's instance is the object kRefined works on.
TEST_F(Stage2, ThePipelineRefinesOnThePredictedMask) {
  const TiltedBar bar{320, 240, 240, 36, 25.0};
  nets::DetectionOutput out;
  out.object_probability = bar.Paint<float>(CV_32FC1, 0.9f, 0.1f);
  const Eigen::Vector2d p = bar.At(30, 8);
  out.grasps = {At(40, 40, 0, 0.99), At(p.x(), p.y(), -60, 0.9, 70)};
  params_.variant = GraspVariant::kRefined;
  const PipelineResult r = Run(out);
  ASSERT_EQ(r.objects.size(), 1u);
  const ObjectGrasp& o = r.objects[0];
  ASSERT_TRUE(o.grasp.has_value());
  ASSERT_TRUE(o.theta3_deg.has_value());
  EXPECT_NEAR(*o.theta3_deg, -65.0, 0.5);
  EXPECT_TRUE(o.refined);
  EXPECT_NEAR(RadToDeg(o.grasp->theta), *o.theta3_deg, 1e-9);
  EXPECT_NEAR(bar.AcrossOf(o.grasp->x, o.grasp->y), 0.0, 1.0);  // the opened mask's edge
  // The evaluation chooser picks the same refined grasp.
  const std::optional<Grasp> chosen = MakeGraspChooser(params_, 18)(out, input_.bgr);
  ASSERT_TRUE(chosen.has_value());
  EXPECT_DOUBLE_EQ(chosen->x, o.grasp->x);
  EXPECT_DOUBLE_EQ(chosen->theta, o.grasp->theta);
  // kFused leaves the grasp where the detector put it.
  params_.variant = GraspVariant::kFused;
  const ObjectGrasp f = Run(out).objects[0];
  EXPECT_FALSE(f.refined);
  EXPECT_FALSE(f.theta3_deg.has_value());
  EXPECT_DOUBLE_EQ(f.grasp->x, p.x());
  EXPECT_NEAR(f.theta_deg, -60.0, 1e-9);
}

// Without an object mask kRefined is kFused: eq 11 with the box, no θ3, nothing moved.
TEST_F(Stage2, WithoutAMaskTheRefinedVariantIsTheFusedOne) {
  nets::DetectionOutput out;
  out.grasps = {At(175, 128, 10, 0.8)};
  out.object_boxes = {BoxClosingAt(180, 130, 160, 60, 13.0)};
  params_.variant = GraspVariant::kFused;
  const ObjectGrasp f = Run(out).objects[0];
  params_.variant = GraspVariant::kRefined;
  const ObjectGrasp r = Run(out).objects[0];
  EXPECT_TRUE(f.fused);
  EXPECT_TRUE(r.fused);
  EXPECT_NEAR(r.theta_deg, 13.0, 1e-9);
  EXPECT_FALSE(r.theta3_deg.has_value());
  EXPECT_FALSE(r.refined);
  EXPECT_DOUBLE_EQ(r.grasp->x, f.grasp->x);
  EXPECT_DOUBLE_EQ(r.grasp->y, f.grasp->y);
  EXPECT_DOUBLE_EQ(r.grasp->theta, f.grasp->theta);
}

TEST_F(Stage2, NanDepthAtTheSelectedGraspIsTheObjectsStatus) {
  const SyntheticScene scene = UseSyntheticScene();
  const Grasp& g = scene.grasp;
  input_.depth(cv::Rect(static_cast<int>(g.x) - 15, static_cast<int>(g.y) - 15, 31, 31)).setTo(std::nanf(""));
  nets::DetectionOutput out;
  out.object_probability = Probability({cv::Rect(static_cast<int>(g.x) - 30, static_cast<int>(g.y) - 30, 60, 60)});
  out.grasps = {At(20, 20, 0, 0.99), g};
  const PipelineResult r = Run(out);
  ASSERT_EQ(r.objects.size(), 1u);
  EXPECT_EQ(r.objects[0].status, ObjectStatus::kNoDepth);
  EXPECT_NE(r.objects[0].reason.find("no valid depth"), std::string::npos) << r.objects[0].reason;
  EXPECT_DOUBLE_EQ(r.objects[0].grasp->x, g.x);
  EXPECT_FALSE(r.objects[0].pose.has_value());
}

// ObjectSource::kDepth: the objects are what stands above the table in the depth image, whatever
// the branch predicted; a frame with nothing on the table falls back to the branch's instances, and
// without depth or intrinsics it is a one-line DataError.
TEST_F(Stage2, ObjectsFromDepthAreWhatStandsOnTheTable) {
  const SyntheticScene scene = UseSyntheticScene();
  const Grasp& g = scene.grasp;
  nets::DetectionOutput out;
  // The branch sees two objects, neither of them the box; the best grasp lies on the first.
  out.object_probability = Probability({cv::Rect(10, 10, 60, 60), cv::Rect(560, 400, 60, 60)});
  out.grasps = {At(40, 40, 0, 0.99), At(g.x, g.y, RadToDeg(g.theta), 0.5, g.w, g.h)};
  params_.objects = ObjectSource::kDepth;
  const PipelineResult r = Run(out);
  EXPECT_EQ(r.object_source, "depth");
  ASSERT_EQ(r.objects.size(), 1u);
  ASSERT_TRUE(r.objects[0].grasp.has_value());
  EXPECT_DOUBLE_EQ(r.objects[0].grasp->x, g.x);
  EXPECT_EQ(r.object_labels.at<std::int32_t>(static_cast<int>(g.y) + 12, static_cast<int>(g.x)), 1);
  EXPECT_EQ(r.object_labels.at<std::int32_t>(40, 40), 0);
  // The branch's own objects, as before.
  params_.objects = ObjectSource::kMask;
  const PipelineResult m = Run(out);
  EXPECT_EQ(m.object_source, "mask");
  EXPECT_EQ(m.objects.size(), 2u);
  // An empty table: nothing stands on it, so the branch's instances are the objects.
  params_.objects = ObjectSource::kDepth;
  // (The demo camera looks straight down: the table is one depth, the corner pixel's.)
  cv::Mat flat(scene.depth.size(), CV_32FC1, cv::Scalar(scene.depth.at<float>(5, 5)));
  input_.depth = flat;
  EXPECT_EQ(Run(out).object_source, "mask");
  // Without depth.
  input_.depth = cv::Mat();
  input_.camera.reset();
  input_.X_BC.reset();
  EXPECT_NE(test::ErrorOf<DataError>([&] { Run(out); }).find("objects from depth need a depth image"), std::string::npos);
  EXPECT_EQ(ToString(ParseObjectSource("depth")), std::string("depth"));
  EXPECT_NE(test::ErrorOf<std::invalid_argument>([] { ParseObjectSource("lidar"); }).find("\"lidar\""), std::string::npos);
}

TEST_F(Stage2, TheBackgroundIsPaintedInTheModelsFillColourBeforeDetection) {
  input_.background = input_.bgr.clone();
  input_.bgr(cv::Rect(100, 100, 160, 120)).setTo(cv::Scalar(20, 40, 60));
  nets::DetectionOutput out;
  out.grasps = {At(180, 160, 0, 0.9)};
  const PipelineResult r = Run(out);
  ASSERT_TRUE(r.foreground_fraction.has_value());
  EXPECT_NEAR(*r.foreground_fraction, 160.0 * 120.0 / (kW * kH), 2e-3);
  const cv::Scalar fill = nets::FillColour(nets::ModelConfig{});
  const cv::Vec3b bg = seen_.at<cv::Vec3b>(10, 10), fg = seen_.at<cv::Vec3b>(160, 180);
  for (int c = 0; c < 3; ++c) EXPECT_EQ(bg[c], cv::saturate_cast<uchar>(fill[c])) << c;
  EXPECT_EQ(fg, cv::Vec3b(20, 40, 60));
  // Without a background nothing is masked.
  input_.background = cv::Mat();
  EXPECT_FALSE(Run(out).foreground_fraction.has_value());
  EXPECT_EQ(seen_.at<cv::Vec3b>(10, 10), cv::Vec3b(200, 200, 200));
}

TEST_F(Stage2, ABackgroundThatDoesNotFitIsAOneLineErrorNamingBothSizes) {
  input_.background = cv::Mat(240, 320, CV_8UC3, cv::Scalar(0, 0, 0));
  const std::string what = test::ErrorOf<DataError>([&] { Run({}); });
  EXPECT_NE(what.find("320x240"), std::string::npos) << what;
  EXPECT_NE(what.find("640x480"), std::string::npos) << what;
  EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  EXPECT_THROW(CheckPipelineInput(input_), DataError);  // before any model is loaded
  input_.background = cv::Mat(kH, kW, CV_8UC1, cv::Scalar(0));
  EXPECT_THROW(Run({}), std::invalid_argument);
}

TEST_F(Stage2, TheEvaluationChooserIsTheTopGraspForAStage1ModelWhateverTheVariant) {
  nets::DetectionOutput out;
  out.grasps = {At(300, 50, 0, 0.99), At(130, 120, 30, 0.7)};
  for (const GraspVariant v : {GraspVariant::kStage1, GraspVariant::kSelected, GraspVariant::kFused,
                               GraspVariant::kRefined}) {
    params_.variant = v;
    const auto choose = MakeGraspChooser(params_, 18);
    const std::optional<Grasp> g = choose(out, input_.bgr);
    ASSERT_TRUE(g.has_value()) << ToString(v);
    EXPECT_DOUBLE_EQ(g->score, 0.99) << ToString(v);
  }
  EXPECT_FALSE(MakeGraspChooser(params_, 18)(nets::DetectionOutput{}, input_.bgr).has_value());
  // With a mask the selection scores the grasp on the object.
  out.object_probability = Probability({{100, 100, 120, 60}});
  params_.variant = GraspVariant::kSelected;
  EXPECT_DOUBLE_EQ(MakeGraspChooser(params_, 18)(out, input_.bgr)->score, 0.7);
  params_.variant = GraspVariant::kStage1;
  EXPECT_DOUBLE_EQ(MakeGraspChooser(params_, 18)(out, input_.bgr)->score, 0.99);
  EXPECT_THROW(MakeGraspChooser(params_, 1), std::invalid_argument);
}

TEST_F(Stage2, VariantNamesRoundTripAndABadOneIsNamed) {
  for (const GraspVariant v : {GraspVariant::kStage1, GraspVariant::kSelected, GraspVariant::kFused,
                               GraspVariant::kRefined}) {
    EXPECT_EQ(ParseGraspVariant(ToString(v)), v);
  }
  EXPECT_STREQ(ToString(GraspVariant::kRefined), "refined");
  EXPECT_EQ(ParseGraspVariant("refined"), GraspVariant::kRefined);
  EXPECT_THROW(ParseGraspVariant("foil"), std::invalid_argument);  // removed: docs/experiments/not-kept.md
  const std::string what = test::ErrorOf<std::invalid_argument>([] { ParseGraspVariant("fusion"); });
  EXPECT_NE(what.find("\"fusion\""), std::string::npos) << what;
  for (const char* choice : {"stage1", "selected", "fused", "refined"}) {
    EXPECT_NE(what.find(choice), std::string::npos) << choice << ": " << what;
  }
  params_.mask_threshold = 1.0;
  const std::string bad = test::ErrorOf<std::invalid_argument>([&] { Run({}); });
  EXPECT_NE(bad.find("mask_threshold"), std::string::npos) << bad;
}

TEST_F(Stage2, TheReportCarriesThetaOneThetaTwoAndTheBox) {
  nets::DetectionOutput out;
  out.object_probability = Probability({{100, 100, 160, 60}});
  out.grasps = {At(175, 128, 10, 0.8)};
  out.object_boxes = {BoxClosingAt(180, 130, 160, 60, 13.0)};
  const PipelineResult r = Run(out);
  const nlohmann::json j = ObjectGraspToJson(r.objects[0]);
  EXPECT_NEAR(j["theta1_deg"].get<double>(), 10.0, 1e-9);
  EXPECT_NEAR(j["theta2_deg"].get<double>(), 13.0, 1e-9);
  EXPECT_NEAR(j["theta_deg"].get<double>(), 13.0, 1e-9);
  EXPECT_NEAR(j["grasp"]["theta_deg"].get<double>(), 13.0, 1e-9);
  EXPECT_TRUE(j["fused"].get<bool>());
  EXPECT_TRUE(j["theta3_deg"].is_null());  // only kRefined measures the mask's axis
  EXPECT_FALSE(j["refined"].get<bool>());
  EXPECT_GT(j["mask_area_px"].get<int>(), 9000);
  EXPECT_DOUBLE_EQ(j["box"]["x"].get<double>(), 180.0);
  EXPECT_TRUE(j["position_base_m"].is_null());
  EXPECT_EQ(j["status"], "image_only");
  // The drawing tints the mask, draws the box in green and the grasp.
  cv::Mat canvas = input_.bgr.clone();
  DrawPipelineResult(canvas, r);
  EXPECT_NE(canvas.at<cv::Vec3b>(105, 105), input_.bgr.at<cv::Vec3b>(105, 105));  // tinted
  EXPECT_EQ(canvas.at<cv::Vec3b>(300, 500), input_.bgr.at<cv::Vec3b>(300, 500));  // background untouched
  int green = 0;
  for (int row = 0; row < kH; ++row) {
    for (int col = 0; col < kW; ++col) {
      const cv::Vec3b p = canvas.at<cv::Vec3b>(row, col);
      if (p[1] > 150 && p[0] < 80 && p[2] < 80) ++green;
    }
  }
  EXPECT_GT(green, 200);
}

TEST(DrawRankedGrasps, DrawsOnlyTheTopGrasps) {
  cv::Mat canvas(200, 300, CV_8UC3, cv::Scalar::all(255));
  PipelineResult r;
  Grasp a, b;
  a.x = 60;
  a.y = 100;
  b.x = 240;
  b.y = 100;
  a.w = b.w = 40;
  a.h = b.h = 20;
  r.ranked = {a, b};
  DrawRankedGrasps(canvas, r, 1);
  const auto changed = [&](int x0, int x1) {
    for (int y = 0; y < canvas.rows; ++y)
      for (int x = x0; x < x1; ++x)
        if (canvas.at<cv::Vec3b>(y, x) != cv::Vec3b(255, 255, 255)) return true;
    return false;
  };
  EXPECT_TRUE(changed(0, 150));
  EXPECT_FALSE(changed(150, 300));
  DrawRankedGrasps(canvas, r, 1000);  // more than there are: all of them
  EXPECT_TRUE(changed(150, 300));
}

}  // namespace
}  // namespace graspkit
