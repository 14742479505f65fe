// Torch-free parts of graspkit::nets: configurations, angle bins, letterbox, augmentation.
#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "graspkit/core/angles.h"
#include "graspkit/core/error.h"
#include "graspkit/nets/letterbox.h"
#include "graspkit/nets/model_config.h"
#include "graspkit/nets/train_config.h"
#include "error_of.h"

namespace graspkit::nets {
namespace {

using test::ErrorOf;

TEST(ModelConfig, JsonRoundTripIsExact) {
  ModelConfig c = PaperModelConfig();
  c.anchor_ratios = {0.3, 0.7};
  c.pyramid = PyramidKind::kFpn;
  EXPECT_EQ(ToJson(ModelConfigFromJson(ToJson(c))), ToJson(c));
  TrainConfig t;
  t.schedule = LrSchedule::kStep;
  t.seed = 12345678901234ull;
  t.augment.rotation_deg = 45;
  EXPECT_EQ(ToJson(TrainConfigFromJson(ToJson(t))), ToJson(t));
}

TEST(ModelConfig, StrictJsonNamesTheKey) {
  nlohmann::json j = ToJson(ModelConfig{});
  j["backbone_dpeth"] = 18;
  EXPECT_THROW(ModelConfigFromJson(j), DataError);
  EXPECT_NE(ErrorOf([&] { ModelConfigFromJson(j); }).find("unknown key \"backbone_dpeth\""), std::string::npos);
  j = ToJson(ModelConfig{});
  j.erase("pyramid");
  EXPECT_NE(ErrorOf([&] { ModelConfigFromJson(j); }).find("missing key \"pyramid\""), std::string::npos);
  j = ToJson(ModelConfig{});
  j["backbone_depth"] = "18";
  EXPECT_NE(ErrorOf([&] { ModelConfigFromJson(j); }).find("\"backbone_depth\" must be an integer"), std::string::npos);
  j = ToJson(ModelConfig{});
  j["backbone_depth"] = 19;
  EXPECT_NE(ErrorOf([&] { ModelConfigFromJson(j); }).find("backbone_depth: expected 18, 34, 50 or 101, got 19"),
            std::string::npos);
  j = ToJson(ModelConfig{});
  j["pyramid"] = "pan";
  EXPECT_NE(ErrorOf([&] { ModelConfigFromJson(j); }).find("\"pan\""), std::string::npos);
}

// The keys of removed levers (docs/experiments/not-kept.md): a file that holds one at its "off"
// value loads as before; any other value is refused in one line naming the key.
TEST(ModelConfig, RetiredKeysLoadWhenOffAndNameThemselvesOtherwise) {
  struct Retired {
    std::string key;
    nlohmann::json off, on;
  };
  const std::vector<Retired> retired = {
      {"head_box_voting_iou", 0.0, 0.3},
      {"head_quality", false, true},
      {"quality_power", 1.0, 2.0},
      {"head_multi_label_angles", false, true},  // written by every checkpoint of its time
      {"head_bin_quality", false, true},
      {"bin_quality_power", 1.0, 2.0},
      {"bin_quality_weight", 1.0, 0.5},
  };
  for (const auto& [key, off, on] : retired) {
    nlohmann::json j = ToJson(ModelConfig{});
    EXPECT_FALSE(j.contains(key)) << key;
    j[key] = off;
    EXPECT_EQ(ToJson(ModelConfigFromJson(j, "checkpoint m.pt: model_config")), ToJson(ModelConfig{})) << key;
    nlohmann::json erased = j;
    EraseAbsentDefaultsOfModel(erased);
    EXPECT_FALSE(erased.contains(key)) << key;
    j[key] = on;
    const std::string e = ErrorOf<DataError>([&] { ModelConfigFromJson(j, "checkpoint m.pt: model_config"); });
    EXPECT_NE(e.find("checkpoint m.pt: model_config: key \"" + key + "\""), std::string::npos) << e;
    EXPECT_NE(e.find("removed"), std::string::npos) << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  }
}

// train --config: any subset of the recipe's keys over a base, strictly.
TEST(TrainRecipe, PartsOverlayTheBaseAndUnknownKeysAreNamed) {
  TrainRecipe base;
  base.model = PaperModelConfig();
  EXPECT_EQ(ToJson(TrainRecipeFromJson(ToJson(base), "r.json")), ToJson(base));
  const nlohmann::json part = nlohmann::json::parse(R"({"model": {"pyramid": "fpn"}, "train": {"augment": {"colour": 0.2}}})");
  const TrainRecipe r = TrainRecipeFromJson(part, "r.json", base);
  EXPECT_EQ(r.model.pyramid, PyramidKind::kFpn);
  EXPECT_EQ(r.model.backbone_depth, 101);  // the base's
  EXPECT_DOUBLE_EQ(r.train.augment.colour, 0.2);
  EXPECT_DOUBLE_EQ(r.train.augment.rotation_deg, base.train.augment.rotation_deg);
  EXPECT_EQ(ToJson(TrainRecipeFromJson(nlohmann::json::object(), "r.json", base)), ToJson(base));
  for (const char* bad : {R"({"model": {"pyramidd": "fpn"}})", R"({"train": {"augment": {"hue": 1}}})", R"({"extra": 1})"}) {
    const std::string e = ErrorOf<DataError>([&] { TrainRecipeFromJson(nlohmann::json::parse(bad), "r.json"); });
    EXPECT_NE(e.find("r.json"), std::string::npos) << e;
    EXPECT_NE(e.find("unknown key"), std::string::npos) << e;
  }
  EXPECT_THROW(TrainRecipeFromJson(nlohmann::json::parse(R"({"model": 3})"), "r.json"), DataError);
  EXPECT_THROW(TrainRecipeFromJson(nlohmann::json::parse(R"({"train": {"epochs": 0}})"), "r.json"), DataError);
}

TEST(ModelConfig, ValidateNamesTheField) {
  ModelConfig c;
  c.input_width = 330;
  EXPECT_THROW(c.Validate(), std::invalid_argument);
  EXPECT_NE(ErrorOf([&] { c.Validate(); }).find("input_width"), std::string::npos);
  TrainConfig t;
  t.device = "tpu";
  EXPECT_NE(ErrorOf([&] { t.Validate(); }).find("\"tpu\""), std::string::npos);
  EXPECT_THROW(ModelPreset("gpu"), std::invalid_argument);
  EXPECT_EQ(ModelPreset("paper").backbone_depth, 101);
}

// A given override is applied and validated, even a zero; only an absent one keeps the base.
TEST(ModelOverrides, GivenBadValuesAreRejectedNotIgnored) {
  const ModelConfig base = CpuModelConfig();
  EXPECT_EQ(ToJson(ApplyModelOverrides(base, {})), ToJson(base));
  auto error_of = [&](auto set) {
    ModelOverrides o;
    set(o);
    return ErrorOf([&] { ApplyModelOverrides(base, o); });
  };
  EXPECT_NE(error_of([](ModelOverrides& o) { o.backbone_width = 0.0; }).find("backbone_width"), std::string::npos);
  EXPECT_NE(error_of([](ModelOverrides& o) { o.backbone_width = -1.0; }).find("got -1"), std::string::npos);
  EXPECT_NE(error_of([](ModelOverrides& o) { o.backbone_width = std::nan(""); }).find("backbone_width"),
            std::string::npos);
  EXPECT_NE(error_of([](ModelOverrides& o) { o.pyramid_channels = 0; }).find("pyramid_channels"), std::string::npos);
  EXPECT_NE(error_of([](ModelOverrides& o) { o.head_hidden = 0; }).find("head_hidden"), std::string::npos);
  EXPECT_NE(error_of([](ModelOverrides& o) { o.backbone_depth = 0; }).find("backbone_depth"), std::string::npos);
  EXPECT_NE(error_of([](ModelOverrides& o) { o.pyramid = ""; }).find("pyramid"), std::string::npos);
  EXPECT_NE(error_of([](ModelOverrides& o) { o.input = ""; }).find("WIDTHxHEIGHT"), std::string::npos);
  ModelOverrides o;
  o.backbone_width = 0.25;
  o.pyramid_channels = 32;
  EXPECT_EQ(ApplyModelOverrides(base, o).backbone_width, 0.25);
  EXPECT_EQ(ApplyModelOverrides(base, o).attention_channels, 16);
}

// `train --epochs ...` over a recipe: a given override replaces the recipe's value and is
// validated; an absent one keeps it.
TEST(TrainOverrides, GivenOnesReplaceTheRecipesAndAreValidated) {
  TrainConfig base;
  base.epochs = 7;
  base.device = "cpu";
  EXPECT_EQ(ApplyTrainOverrides(base, {}).epochs, 7);
  TrainOverrides o;
  o.epochs = 3;
  o.init_weights = "start.pt";
  o.threads = 4;
  o.accumulate_steps = 2;
  const TrainConfig c = ApplyTrainOverrides(base, o);
  EXPECT_EQ(c.epochs, 3);
  EXPECT_EQ(c.init_weights, "start.pt");
  EXPECT_EQ(c.threads, 4);
  EXPECT_EQ(c.accumulate_steps, 2);
  EXPECT_EQ(c.device, "cpu");
  o.epochs = 0;
  EXPECT_THROW(ApplyTrainOverrides(base, o), std::invalid_argument);
}

// Issue 14 row 7: a canvas far beyond any camera reached OpenCV's allocator.
TEST(ModelOverrides, CanvasSizeIsBounded) {
  ModelOverrides o;
  o.input = "160000x128000";
  const std::string e = ErrorOf([&] { ApplyModelOverrides(CpuModelConfig(), o); });
  EXPECT_NE(e.find("input_width: expected a multiple of 16 in [64, 4096], got 160000"), std::string::npos) << e;
  o.input = "4096x4112";
  EXPECT_NE(ErrorOf([&] { ApplyModelOverrides(CpuModelConfig(), o); }).find("input_height"), std::string::npos);
  o.input = "4096x4096";
  EXPECT_EQ(ApplyModelOverrides(CpuModelConfig(), o).input_height, 4096);
}

TEST(ModelConfig, ArchitectureDifferencesListOnlyWeightShapes) {
  ModelConfig a, b;
  b.rpn_post_nms_test = 7;  // inference parameter: compatible
  b.input_width = 640;
  EXPECT_TRUE(ArchitectureDifferences(a, b).empty());
  b.backbone_depth = 34;
  b.pyramid = PyramidKind::kFpn;
  const auto d = ArchitectureDifferences(a, b);
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(d[0], "backbone_depth: 18 vs 34");
  EXPECT_EQ(d[1], "pyramid: \"afpn\" vs \"fpn\"");
}

TEST(AngleBins, CoverHalfTurnInTenDegreeBins) {
  EXPECT_EQ(AngleToBin(DegToRad(-90), 18), 0);
  EXPECT_EQ(AngleToBin(DegToRad(-80.01), 18), 0);
  EXPECT_EQ(AngleToBin(DegToRad(-79.99), 18), 1);
  EXPECT_EQ(AngleToBin(DegToRad(0.5), 18), 9);
  EXPECT_EQ(AngleToBin(DegToRad(89.99), 18), 17);
  EXPECT_EQ(AngleToBin(DegToRad(90), 18), 0);  // period π
  EXPECT_EQ(AngleToBin(DegToRad(185), 18), AngleToBin(DegToRad(5), 18));
  for (int b = 0; b < 18; ++b) {
    EXPECT_EQ(AngleToBin(BinToAngle(b, 18), 18), b);
    EXPECT_NEAR(RadToDeg(BinToAngle(b, 18)), -85.0 + 10.0 * b, 1e-9);
  }
}

TEST(Letterbox, FitsCentresAndInverts) {
  const Letterbox box = FitLetterbox({640, 480}, {320, 240});
  EXPECT_DOUBLE_EQ(box.scale, 0.5);
  EXPECT_DOUBLE_EQ(box.offset_x, 0.0);
  EXPECT_DOUBLE_EQ(box.offset_y, 0.0);
  const Letterbox crop = FitLetterbox({224, 224}, {320, 240});
  EXPECT_NEAR(crop.scale, 240.0 / 224.0, 1e-12);
  EXPECT_NEAR(crop.offset_x, 40.0, 1e-9);
  const Grasp g{100.5, 80.25, 30, 12, 0.4, 0.7};
  const Grasp back = CanvasToImage(ImageToCanvas(g, crop), crop);
  EXPECT_NEAR(back.x, g.x, 1e-9);
  EXPECT_NEAR(back.y, g.y, 1e-9);
  EXPECT_NEAR(back.w, g.w, 1e-9);
  EXPECT_NEAR(back.h, g.h, 1e-9);
  EXPECT_EQ(back.theta, g.theta);
  EXPECT_EQ(back.score, g.score);
  EXPECT_THROW(FitLetterbox({0, 10}, {320, 240}), std::invalid_argument);
  const cv::Mat out = ApplyLetterbox(cv::Mat(224, 224, CV_8UC3, cv::Scalar(10, 20, 30)), crop, {320, 240},
                                     cv::Scalar(1, 2, 3));
  EXPECT_EQ(out.size(), cv::Size(320, 240));
  EXPECT_EQ(out.at<cv::Vec3b>(120, 5), cv::Vec3b(1, 2, 3));      // border
  EXPECT_EQ(out.at<cv::Vec3b>(120, 160), cv::Vec3b(10, 20, 30));  // image
}

TEST(Letterbox, TransformGraspFollowsRotationAndMirror) {
  const Grasp g{50, 40, 20, 10, DegToRad(30)};
  // Mirror x → −x: θ → −θ.
  const Grasp m = TransformGrasp(g, cv::Matx23d(-1, 0, 100, 0, 1, 0));
  EXPECT_NEAR(m.x, 50, 1e-9);
  EXPECT_NEAR(RadToDeg(m.theta), -30, 1e-9);
  EXPECT_NEAR(m.w, 20, 1e-9);
  EXPECT_NEAR(m.h, 10, 1e-9);
  // Rotation counter-clockwise on screen by 40° (y down): θ → θ + 40°.
  const double a = DegToRad(40);
  const Grasp r = TransformGrasp(g, cv::Matx23d(std::cos(a), std::sin(a), 0, -std::sin(a), std::cos(a), 0));
  EXPECT_NEAR(RadToDeg(r.theta), 70, 1e-9);
  EXPECT_NEAR(r.w, 20, 1e-9);
}

// The augmentation moves labels with pixels: a grasp rectangle painted into the image must land
// exactly where its transformed label says, for any seed.
TEST(Augment, LabelsMoveWithThePixels) {
  const cv::Size canvas(160, 128);
  AugmentConfig aug;
  aug.brightness = 0;
  aug.contrast = 0;
  aug.colour = 0;
  aug.flip_probability = 0.5;
  aug.translation = 0.1;
  const Grasp g{120, 90, 60, 24, DegToRad(20)};
  cv::Mat image(180, 240, CV_8UC3, cv::Scalar(0, 0, 0));
  std::vector<cv::Point> poly;
  for (const auto& c : g.ToCorners()) poly.emplace_back(static_cast<int>(std::lround(c.x())), static_cast<int>(std::lround(c.y())));
  cv::fillConvexPoly(image, poly, cv::Scalar(255, 255, 255));
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    std::mt19937_64 rng(seed);
    const CanvasSample s = AugmentToCanvas(image, {g}, canvas, aug, cv::Scalar(0, 0, 0), rng);
    ASSERT_EQ(s.bgr.size(), canvas);
    if (s.grasps.empty()) continue;  // centre moved off the canvas
    ASSERT_EQ(s.grasps.size(), 1u);
    const Grasp& t = s.grasps[0];
    const Eigen::Vector2d d = t.OpeningDirection();
    const Eigen::Vector2d j(-d.y(), d.x());
    int inside_bright = 0, inside = 0, outside_dark = 0, outside = 0;
    for (double u = -0.4; u <= 0.4; u += 0.1) {
      for (double v = -0.3; v <= 0.3; v += 0.15) {
        const Eigen::Vector2d p = Eigen::Vector2d(t.x, t.y) + d * (u * t.w) + j * (v * t.h);
        const Eigen::Vector2d q = Eigen::Vector2d(t.x, t.y) + d * ((u > 0 ? 0.75 : -0.75) * t.w) + j * (v * t.h);
        auto px = [&](const Eigen::Vector2d& a) -> int {
          const int x = static_cast<int>(std::lround(a.x())), y = static_cast<int>(std::lround(a.y()));
          if (x < 0 || y < 0 || x >= canvas.width || y >= canvas.height) return -1;
          return s.bgr.at<cv::Vec3b>(y, x)[0];
        };
        if (px(p) >= 0) {
          ++inside;
          inside_bright += px(p) > 200;
        }
        if (px(q) >= 0) {
          ++outside;
          outside_dark += px(q) < 50;
        }
      }
    }
    EXPECT_EQ(inside_bright, inside) << "seed " << seed;
    EXPECT_EQ(outside_dark, outside) << "seed " << seed;
  }
}

// The stage-2 keys are optional: a configuration written before stage 2 (all of today's other
// keys, none of these) reads as stage 1 alone; one written now round-trips them.
TEST(ModelConfig, CheckpointsBeforeStageTwoLoadWithoutHeads) {
  nlohmann::json j = ToJson(ModelConfig{});
  EXPECT_EQ(j.at("segmentation_channels"), 32);
  for (const char* key : {"segmentation_channels", "center_channels", "segmentation_threshold", "center_max_objects",
                          "center_score_threshold"}) {
    j.erase(key);
  }
  const ModelConfig old = ModelConfigFromJson(j);
  EXPECT_EQ(old.segmentation_channels, 0);
  EXPECT_EQ(old.center_channels, 0);
  EXPECT_DOUBLE_EQ(old.segmentation_threshold, 0.5);
  const std::vector<std::string> d = ArchitectureDifferences(old, ModelConfig{});
  ASSERT_EQ(d.size(), 2u);
  EXPECT_EQ(d[0], "center_channels: 0 vs 32");  // in key order
  EXPECT_EQ(d[1], "segmentation_channels: 0 vs 32");
  nlohmann::json t = ToJson(TrainConfig{});
  t.erase("segmentation_weight");
  t.erase("center_weight");
  EXPECT_DOUBLE_EQ(TrainConfigFromJson(t).segmentation_weight, 1.0);
  nlohmann::json bad = ToJson(ModelConfig{});
  bad["center_channels"] = 2;
  EXPECT_NE(ErrorOf<DataError>([&] { ModelConfigFromJson(bad); }).find("center_channels"), std::string::npos);
}

// Masks move with the pixels (the same map as the image), and canvas maps come back to the image.
TEST(Augment, ObjectLabelsMoveWithThePixels) {
  const cv::Size canvas(160, 128);
  AugmentConfig aug;
  aug.brightness = aug.contrast = aug.colour = 0;
  cv::Mat image(180, 240, CV_8UC3, cv::Scalar(0, 0, 0));
  cv::Mat labels = cv::Mat::zeros(image.size(), CV_32SC1);
  cv::rectangle(image, cv::Rect(100, 60, 50, 30), cv::Scalar(255, 255, 255), cv::FILLED);
  cv::rectangle(labels, cv::Rect(100, 60, 50, 30), cv::Scalar(3), cv::FILLED);
  for (std::uint64_t seed = 0; seed < 10; ++seed) {
    std::mt19937_64 rng(seed);
    const CanvasSample s = AugmentToCanvas(image, {}, canvas, aug, cv::Scalar(0, 0, 0), rng);
    const cv::Mat moved = WarpLabelsToCanvas(labels, s.image_to_canvas, canvas);
    ASSERT_EQ(moved.type(), CV_32SC1);
    int agree = 0, total = 0;
    for (int y = 0; y < canvas.height; ++y) {
      for (int x = 0; x < canvas.width; ++x) {
        const bool bright = s.bgr.at<cv::Vec3b>(y, x)[0] > 127, object = moved.at<int>(y, x) == 3;
        agree += bright == object;
        ++total;
        EXPECT_TRUE(moved.at<int>(y, x) == 0 || moved.at<int>(y, x) == 3);
      }
    }
    EXPECT_GT(static_cast<double>(agree) / total, 0.99) << "seed " << seed;
  }
  EXPECT_NE(ErrorOf<std::invalid_argument>([&] { WarpLabelsToCanvas(cv::Mat(4, 4, CV_8UC1), cv::Matx23d::eye(), canvas); })
                .find("CV_32SC1"),
            std::string::npos);

  const Letterbox box = FitLetterbox(image.size(), canvas);
  cv::Mat on_canvas = cv::Mat::zeros(canvas, CV_32FC1);
  const RotatedBox object{125 * box.scale + box.offset_x, 75 * box.scale + box.offset_y, 50 * box.scale,
                          30 * box.scale, 0.0, 0.9};
  cv::rectangle(on_canvas, cv::Rect(cv::Point(static_cast<int>(100 * box.scale + box.offset_x), static_cast<int>(60 * box.scale + box.offset_y)),
                                    cv::Size(static_cast<int>(50 * box.scale), static_cast<int>(30 * box.scale))),
                cv::Scalar(1.0), cv::FILLED);
  const cv::Mat back = CanvasMapToImage(on_canvas, box, image.size());
  ASSERT_EQ(back.size(), image.size());
  EXPECT_GT(back.at<float>(75, 125), 0.9f);
  EXPECT_LT(back.at<float>(20, 20), 0.1f);
  const RotatedBox in_image = CanvasToImage(object, box);
  EXPECT_NEAR(in_image.x, 125, 1e-9);
  EXPECT_NEAR(in_image.y, 75, 1e-9);
  EXPECT_NEAR(in_image.w, 50, 1e-9);
  EXPECT_NEAR(in_image.h, 30, 1e-9);
}

TEST(Augment, DisabledIsThePlainLetterbox) {
  AugmentConfig aug;
  aug.enabled = false;
  std::mt19937_64 rng(0);
  const cv::Mat image(48, 64, CV_8UC3, cv::Scalar(5, 6, 7));
  const CanvasSample s = AugmentToCanvas(image, {Grasp{32, 24, 10, 5, 0.1}}, {128, 96}, aug, cv::Scalar(0, 0, 0), rng);
  ASSERT_EQ(s.grasps.size(), 1u);
  EXPECT_NEAR(s.grasps[0].x, 64, 1e-9);
  EXPECT_NEAR(s.grasps[0].w, 20, 1e-9);
  EXPECT_NEAR(s.grasps[0].theta, 0.1, 1e-9);
  EXPECT_THROW(AugmentToCanvas(cv::Mat(), {}, {128, 96}, aug, cv::Scalar(), rng), std::invalid_argument);
}

}  // namespace
}  // namespace graspkit::nets
