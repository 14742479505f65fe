// Training: a tiny detector overfits a few synthetic images; resuming continues a run.
#include <cmath>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <torch/torch.h>

#include "graspkit/core/angles.h"
#include "graspkit/core/error.h"
#include "graspkit/core/rectangle_metric.h"
#include "graspkit/core/rotated_box.h"
#include "nets/checkpoint.h"
#include "graspkit/nets/evaluate.h"
#include "graspkit/nets/grasp_detector.h"
#include "graspkit/nets/train.h"
#include "test_util.h"

namespace graspkit::nets {
namespace {

// A light table with one dark bar per image; the grasp closes across the bar's middle.
std::vector<LabeledImage> BarImages() {
  struct Bar {
    double x, y, angle_deg;
  };
  const std::vector<Bar> bars{{60, 45, 10}, {100, 70, 75}, {80, 50, -40}, {70, 65, 120}};
  std::vector<LabeledImage> out;
  for (size_t i = 0; i < bars.size(); ++i) {
    LabeledImage im;
    im.name = test::SampleName(static_cast<int>(100 + i));
    im.id = static_cast<int>(100 + i);
    im.group = "bars";
    im.bgr = cv::Mat(120, 160, CV_8UC3, cv::Scalar(200, 210, 220));
    // The bar: 70 px long along angle_deg, 14 px thick.
    const Grasp bar{bars[i].x, bars[i].y, 70, 14, DegToRad(bars[i].angle_deg)};
    std::vector<cv::Point> poly;
    for (const auto& c : bar.ToCorners()) poly.emplace_back(static_cast<int>(std::lround(c.x())), static_cast<int>(std::lround(c.y())));
    cv::fillConvexPoly(im.bgr, poly, cv::Scalar(40, 60, 150));
    // The grasp: opening across the bar (perpendicular), jaws 16 px.
    im.grasps.push_back(Grasp{bars[i].x, bars[i].y, 30, 16, WrapHalfPi(DegToRad(bars[i].angle_deg + 90))});
    out.push_back(im);
  }
  return out;
}

ModelConfig OverfitModel() {
  ModelConfig c;
  c.backbone_depth = 18;
  c.backbone_width = 0.25;
  c.pyramid = PyramidKind::kAfpn;
  c.pyramid_channels = 32;
  c.attention_channels = 16;
  c.head_hidden = 64;
  c.input_width = 128;
  c.input_height = 96;
  c.anchor_sizes = {16, 32, 64, 128};
  c.rpn_pre_nms_train = 300;
  c.rpn_post_nms_train = 100;
  c.rpn_pre_nms_test = 200;
  c.rpn_post_nms_test = 50;
  c.head_batch_per_image = 64;
  // Chu et al.'s pooling of the box itself: on these thin bars it learns the angles in about 50
  // iterations, the context square (the default) in about twice as many.
  c.roi_context = 0.0;
  return c;
}

// The smallest of these models, for the tests of the run's bookkeeping (resume, init, stop).
ModelConfig SmallModel() {
  ModelConfig m = OverfitModel();
  m.backbone_width = 0.125;
  m.pyramid_channels = 16;
  m.head_hidden = 16;
  return m;
}

TrainConfig OverfitTraining() {
  TrainConfig t;
  t.epochs = 100;
  t.batch_size = 4;
  t.lr = 0.02;
  t.warmup_iters = 10;
  t.warmup_factor = 0.1;
  t.schedule = LrSchedule::kCosine;
  t.threads = 2;
  t.seed = 1;
  t.checkpoint_every_iters = 0;
  t.monitor_every_epochs = 50;
  t.augment.enabled = false;
  return t;
}

class Recorder : public TrainObserver {
 public:
  void OnIteration(const IterationReport& r) override { losses.push_back(r.loss.total); }
  std::vector<double> losses;
};

TEST(Train, TinyDetectorOverfitsAFewImages) {
  test::TempDir dir;
  const std::vector<LabeledImage> images = BarImages();
  Recorder recorder;
  // 150 epochs: at 100 one of the four bars stayed missed on an AMD EPYC machine (oneDNN's kernels
  // and their rounding differ between CPUs), where the earlier sessions' machines had all four.
  TrainConfig t = OverfitTraining();
  t.epochs = 150;
  const TrainResult r =
      TrainDetector(OverfitModel(), t, images, images, TrainRun{dir.path() / "overfit.pt", false}, &recorder);
  ASSERT_TRUE(r.finished);
  ASSERT_EQ(r.history.size(), 150u);
  ASSERT_GE(recorder.losses.size(), 150u);
  // The loss falls: the last five iterations average far below the first five.
  double first = 0, last = 0;
  for (int i = 0; i < 5; ++i) {
    first += recorder.losses[i];
    last += recorder.losses[recorder.losses.size() - 1 - i];
  }
  EXPECT_LT(last, 0.3 * first) << "first " << first / 5 << " last " << last / 5;
  // The rectangle metric reaches 1.0 on the training images, measured by the loop...
  EXPECT_EQ(r.history.back().monitor_images, 4);
  EXPECT_DOUBLE_EQ(r.history.back().monitor_accuracy.at("0.25"), 1.0);
  // ... and by the detector loaded from the checkpoint.
  DetectorOptions options;
  options.threads = 2;
  const std::unique_ptr<GraspDetector> detector = CreateGraspDetector(dir.path() / "overfit.pt", options);
  const EvaluationResult e = Evaluate(*detector, images);
  EXPECT_EQ(e.overall.images(), 4);
  EXPECT_DOUBLE_EQ(e.overall.Accuracy(0.25), 1.0);
  EXPECT_GT(e.ms_per_image, 0.0);
  ASSERT_EQ(e.per_image.size(), images.size());  // each image's score, in input order
  for (size_t i = 0; i < images.size(); ++i) {
    EXPECT_EQ(e.per_image[i].name, images[i].name);
    EXPECT_EQ(e.per_image[i].id, images[i].id);
    EXPECT_GT(e.per_image[i].iou, 0.25);
  }
}

// Stage 2: the same bars with their masks. The segmentation branch learns the bar's pixels and the
// R-CenterNet head its rotated box; θ2 (the box's short side) is the grasp's angle.
void TrainStageTwoAndCheck(int center_backbone_channels, double angle_tolerance_deg) {
  test::TempDir dir;
  std::vector<LabeledImage> images = BarImages();
  for (LabeledImage& im : images) {
    im.object_labels = cv::Mat::zeros(im.bgr.size(), CV_32SC1);
    cv::Mat dark;
    cv::inRange(im.bgr, cv::Scalar(40, 60, 150), cv::Scalar(40, 60, 150), dark);
    im.object_labels.setTo(1, dark);
  }
  ModelConfig m = OverfitModel();
  m.segmentation_channels = 16;
  m.center_channels = 16;
  m.center_backbone_channels = center_backbone_channels;
  m.center_score_threshold = 0.2;
  TrainConfig t = OverfitTraining();
  t.epochs = 120;
  Recorder recorder;
  const TrainResult r = TrainDetector(m, t, images, images, TrainRun{dir.path() / "stage2.pt", false}, &recorder);
  ASSERT_TRUE(r.finished);
  EXPECT_GT(r.history.front().loss.segmentation, 0.0);
  EXPECT_GT(r.history.front().loss.center, 0.0);
  EXPECT_LT(r.history.back().loss.segmentation, 0.5 * r.history.front().loss.segmentation);
  EXPECT_LT(r.history.back().loss.center, 0.5 * r.history.front().loss.center);

  DetectorOptions options;
  options.threads = 2;
  const std::unique_ptr<GraspDetector> detector = CreateGraspDetector(dir.path() / "stage2.pt", options);
  ASSERT_TRUE(detector->HasSegmentation());
  ASSERT_TRUE(detector->HasObjectBoxes());
  for (size_t i = 0; i < images.size(); ++i) {
    SCOPED_TRACE(images[i].name);
    const DetectionOutput out = detector->DetectAll(images[i].bgr, nullptr);
    ASSERT_EQ(out.object_probability.size(), images[i].bgr.size());
    ASSERT_EQ(out.object_probability.type(), CV_32FC1);
    cv::Mat predicted, truth;
    cv::compare(out.object_probability, 0.5, predicted, cv::CMP_GT);
    cv::compare(images[i].object_labels, 0, truth, cv::CMP_GT);
    cv::Mat both, either;
    cv::bitwise_and(predicted, truth, both);
    cv::bitwise_or(predicted, truth, either);
    EXPECT_GT(static_cast<double>(cv::countNonZero(both)) / cv::countNonZero(either), 0.6);
    ASSERT_FALSE(out.object_boxes.empty());
    const RotatedBox& box = out.object_boxes.front();
    EXPECT_NEAR(box.x, images[i].grasps[0].x, 4.0);
    EXPECT_NEAR(box.y, images[i].grasps[0].y, 4.0);
    EXPECT_NEAR(std::max(box.w, box.h), 70.0, 14.0);
    EXPECT_LT(AngleDifferenceMod180Deg(FineAngleDeg(box), RadToDeg(images[i].grasps[0].theta)), angle_tolerance_deg);
  }
  // Evaluate scores the boxes against the labels' minimum-area rectangles: one bar per image.
  const EvaluationResult e = Evaluate(*detector, images);
  EXPECT_EQ(e.object_boxes.images, 4);
  EXPECT_EQ(e.object_boxes.objects, 4);
  EXPECT_EQ(e.object_boxes.found, 4);
  EXPECT_GE(e.object_boxes.predicted, 4);
  EXPECT_GE(e.object_boxes.right, 4);
  EXPECT_GT(e.object_boxes.mean_best_iou, 0.5);
  EXPECT_LT(e.object_boxes.median_angle_error_deg, angle_tolerance_deg);
}

TEST(Train, StageTwoHeadsLearnTheMasksAndBoxes) { TrainStageTwoAndCheck(0, 10.0); }

// The R-CenterNet head on a backbone of its own learns the same boxes, from scratch and in the
// same 120 epochs less exactly (12.8° on one bar when this was written).
TEST(Train, CenterHeadOnItsOwnBackboneLearnsTheBoxes) { TrainStageTwoAndCheck(16, 20.0); }

TEST(Train, ResumeContinuesTheRunAndRejectsAnotherArchitecture) {
  test::TempDir dir;
  const std::vector<LabeledImage> images = BarImages();
  const ModelConfig m = SmallModel();
  TrainConfig t = OverfitTraining();
  t.epochs = 1;
  t.batch_size = 2;
  t.augment.enabled = true;
  const TrainRun run{dir.path() / "run.pt", true};
  const TrainResult first = TrainDetector(m, t, images, {}, run);
  ASSERT_TRUE(first.finished);
  EXPECT_EQ(first.steps, 2);
  LoadedCheckpoint c = LoadCheckpoint(run.checkpoint);
  ASSERT_TRUE(c.state.has_value());
  EXPECT_EQ(c.state->epoch, 1);
  EXPECT_EQ(ToJson(c.state->config), ToJson(t));

  t.epochs = 2;  // extend the run
  const TrainResult second = TrainDetector(m, t, images, {}, run);
  EXPECT_TRUE(second.finished);
  EXPECT_EQ(second.steps, 4);
  EXPECT_EQ(second.history.size(), 2u);
  EXPECT_GE(second.wall_s, first.wall_s);

  // Asking for fewer epochs than done changes nothing, on disk either.
  const auto written = std::filesystem::last_write_time(run.checkpoint);
  TrainConfig fewer = t;
  fewer.epochs = 1;
  const TrainResult same = TrainDetector(m, fewer, images, {}, run);
  EXPECT_TRUE(same.finished);
  EXPECT_EQ(same.epochs_completed, 2);
  EXPECT_EQ(std::filesystem::last_write_time(run.checkpoint), written);
  EXPECT_EQ(LoadCheckpoint(run.checkpoint).state->config.epochs, 2);

  ModelConfig other = m;
  other.backbone_depth = 34;
  EXPECT_THROW(TrainDetector(other, t, images, {}, run), DataError);
  EXPECT_THROW(TrainDetector(m, t, {}, {}, run), std::invalid_argument);
}

// Fine-tuning (TrainConfig::init_weights): the run starts from another run's weights with a fresh
// schedule; a missing file or another architecture is refused before any step.
TEST(Train, InitWeightsStartFromAnotherRunAndRejectAnotherArchitecture) {
  test::TempDir dir;
  const std::vector<LabeledImage> images = BarImages();
  const ModelConfig m = SmallModel();
  TrainConfig t = OverfitTraining();
  t.epochs = 1;
  t.batch_size = 2;
  const TrainRun pre{dir.path() / "pre.pt", false};
  ASSERT_TRUE(TrainDetector(m, t, images, {}, pre).finished);

  TrainConfig fine = t;
  fine.init_weights = pre.checkpoint.string();
  fine.lr = 1e-12;  // practically no update: the weights must be the pre-trained ones
  fine.warmup_iters = 0;
  fine.weight_decay = 0;
  const TrainRun tuned{dir.path() / "tuned.pt", false};
  const TrainResult r = TrainDetector(m, fine, images, {}, tuned);
  EXPECT_TRUE(r.finished);
  EXPECT_EQ(r.steps, 2);  // a fresh count, not the pre-training's
  LoadedCheckpoint a = LoadCheckpoint(pre.checkpoint), b = LoadCheckpoint(tuned.checkpoint);
  const auto pa = a.model->named_parameters(), pb = b.model->named_parameters();
  ASSERT_EQ(pa.size(), pb.size());
  for (const auto& item : pa) {
    EXPECT_TRUE(torch::allclose(item.value(), pb[item.key()], 1e-5, 1e-6)) << item.key();
  }
  EXPECT_EQ(b.state->config.init_weights, pre.checkpoint.string());

  TrainConfig missing = t;
  missing.init_weights = (dir.path() / "absent.pt").string();
  EXPECT_THROW(CheckInitWeights(m, missing), DataError);
  ModelConfig other = m;
  other.backbone_depth = 34;
  try {
    CheckInitWeights(other, fine);
    ADD_FAILURE() << "another architecture was accepted";
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("backbone_depth"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(CheckInitWeights(m, t));  // empty: nothing to check
}

// Asks to stop after `after` iterations, as the CLI's SIGINT flag does.
class StopAfter : public TrainObserver {
 public:
  explicit StopAfter(int after) : after_(after) {}
  void OnIteration(const IterationReport&) override { ++seen_; }
  bool ShouldStop() override { return seen_ >= after_; }

 private:
  int after_, seen_ = 0;
};

// Issue 14 row 22: a stop request ends the run at an iteration boundary with a checkpoint, and a
// resume continues from that iteration.
TEST(Train, StopRequestCheckpointsAtTheIterationAndResumes) {
  test::TempDir dir;
  const std::vector<LabeledImage> images = BarImages();
  const ModelConfig m = SmallModel();
  TrainConfig t = OverfitTraining();
  t.epochs = 2;
  t.batch_size = 1;  // 4 iterations an epoch
  const TrainRun run{dir.path() / "run.pt", true};
  StopAfter stop(1);
  const TrainResult stopped = TrainDetector(m, t, images, {}, run, &stop);
  EXPECT_TRUE(stopped.interrupted);
  EXPECT_FALSE(stopped.finished);
  EXPECT_EQ(stopped.steps, 1);
  const LoadedCheckpoint c = LoadCheckpoint(run.checkpoint);
  ASSERT_TRUE(c.state.has_value());
  EXPECT_EQ(c.state->step, 1);
  EXPECT_EQ(c.state->iteration_in_epoch, 1);
  EXPECT_FALSE(c.state->finished);

  StopAfter at_epoch_end(3);  // the epoch's last iteration: the epoch ends, then the run stops
  const TrainResult second = TrainDetector(m, t, images, {}, run, &at_epoch_end);
  EXPECT_TRUE(second.interrupted);
  EXPECT_EQ(second.steps, 4);
  EXPECT_EQ(second.epochs_completed, 1);

  const TrainResult rest = TrainDetector(m, t, images, {}, run);
  EXPECT_TRUE(rest.finished);
  EXPECT_FALSE(rest.interrupted);
  EXPECT_EQ(rest.steps, 8);
  EXPECT_EQ(rest.history.size(), 2u);
}

}  // namespace
}  // namespace graspkit::nets
