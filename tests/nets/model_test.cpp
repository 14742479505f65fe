// Backbones, pyramids and the assembled detector: shapes, losses, detections, checkpoints.
#include <fstream>
#include <limits>
#include <random>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include "graspkit/core/angles.h"
#include "graspkit/core/error.h"
#include "graspkit/core/file_io.h"
#include "nets/checkpoint.h"
#include "graspkit/nets/grasp_detector.h"
#include "nets/grasp_rcnn.h"
#include "test_util.h"
#include "tiny_model.h"
#include "error_of.h"

namespace graspkit::nets {
namespace {

using test::ErrorOf;
using test::TinyConfig;

std::vector<int64_t> Shape(const torch::Tensor& t) { return t.sizes().vec(); }

TEST(FastConv2d, SingleImageInferenceMatchesTheOrdinaryPath) {
  torch::manual_seed(9);
  EXPECT_TRUE(at::hasMKLDNN()) << "the fast path needs oneDNN; without it only the ordinary path is tested";
  for (int64_t kernel : {1, 3, 7}) {
    for (int64_t stride : {1, 2}) {
      FastConv2d conv(8, 12, kernel, stride, kernel / 2, kernel != 3);
      const torch::Tensor x = torch::randn({1, 8, 9, 11});
      torch::NoGradGuard no_grad;
      const torch::Tensor fast = conv->forward(x);
      const torch::Tensor plain = conv->torch::nn::Conv2dImpl::forward(x);
      ASSERT_EQ(fast.sizes(), plain.sizes());
      EXPECT_TRUE(torch::allclose(fast, plain, 1e-4, 1e-5)) << "kernel " << kernel << " stride " << stride;
    }
  }
  // Same parameter names as torch::nn::Conv2d, so checkpoints are interchangeable.
  FastConv2d conv(2, 3, 3, 1, 1, true);
  std::vector<std::string> names;
  for (const auto& p : conv->named_parameters()) names.push_back(p.key());
  EXPECT_EQ(names, (std::vector<std::string>{"weight", "bias"}));
}

TEST(ResNet, OutputShapesForEveryDepth) {
  torch::NoGradGuard no_grad;
  const torch::Tensor x = torch::randn({2, 3, 80, 96});
  for (int depth : {18, 34, 50, 101}) {
    ResNet net(ResNetOptions{depth, 0.125, 0});
    net->eval();
    const std::vector<torch::Tensor> c = net->forward(x);
    ASSERT_EQ(c.size(), 4u);
    const int64_t e = depth >= 50 ? 4 : 1;
    const std::vector<int64_t> ch{8 * e, 16 * e, 32 * e, 64 * e};
    EXPECT_EQ(net->out_channels(), ch) << "depth " << depth;
    EXPECT_EQ(Shape(c[0]), (std::vector<int64_t>{2, ch[0], 20, 24})) << "depth " << depth;
    EXPECT_EQ(Shape(c[1]), (std::vector<int64_t>{2, ch[1], 10, 12}));
    EXPECT_EQ(Shape(c[2]), (std::vector<int64_t>{2, ch[2], 5, 6}));
    EXPECT_EQ(Shape(c[3]), (std::vector<int64_t>{2, ch[3], 3, 3}));
  }
  EXPECT_THROW(ResNet(ResNetOptions{19, 1.0, 0}), std::invalid_argument);
  EXPECT_THROW(ResNet(ResNetOptions{18, 0.0, 0}), std::invalid_argument);
}

TEST(ResNet, WidthScalesChannelsAndClassifierHasLogits) {
  EXPECT_EQ(ScaledChannels(64, 0.5), 32);
  EXPECT_EQ(ScaledChannels(64, 0.01), 8);
  EXPECT_EQ(ScaledChannels(512, 0.375), 192);
  torch::NoGradGuard no_grad;
  ResNet net(ResNetOptions{18, 0.25, 10});
  net->eval();
  EXPECT_EQ(Shape(net->Classify(torch::randn({3, 3, 64, 64}))), (std::vector<int64_t>{3, 10}));
  ResNet features_only(ResNetOptions{18, 0.25, 0});
  EXPECT_THROW(features_only->Classify(torch::randn({1, 3, 64, 64})), std::logic_error);
}

TEST(FeaturePyramid, FpnAndAfpnKeepEveryLevelsSize) {
  torch::NoGradGuard no_grad;
  ResNet net(ResNetOptions{18, 0.125, 0});
  net->eval();
  const std::vector<torch::Tensor> c = net->forward(torch::randn({2, 3, 80, 96}));
  for (PyramidKind kind : {PyramidKind::kFpn, PyramidKind::kAfpn}) {
    FeaturePyramid p(PyramidOptions{kind, net->out_channels(), 24, 8});
    p->eval();
    const std::vector<torch::Tensor> out = p->forward(c);
    ASSERT_EQ(out.size(), 4u);
    for (int i = 0; i < 4; ++i) {
      EXPECT_EQ(Shape(out[i]), (std::vector<int64_t>{2, 24, c[i].size(2), c[i].size(3)})) << ToString(kind) << " " << i;
    }
  }
  // AFPN has more parameters (bottom-up path + attention) than FPN.
  FeaturePyramid fpn(PyramidOptions{PyramidKind::kFpn, net->out_channels(), 24, 8});
  FeaturePyramid afpn(PyramidOptions{PyramidKind::kAfpn, net->out_channels(), 24, 8});
  EXPECT_GT(afpn->parameters().size(), fpn->parameters().size());
  EXPECT_THROW(FeaturePyramid(PyramidOptions{PyramidKind::kFpn, {8, 16}, 24, 8}), std::invalid_argument);
}

TEST(CosineNonLocal, StartsAsTheIdentityAndPreservesShape) {
  torch::NoGradGuard no_grad;
  CosineNonLocal block(16, 8);
  block->eval();
  const torch::Tensor x = torch::randn({2, 16, 5, 7});
  EXPECT_TRUE(torch::allclose(block->forward(x), x));
  // With a non-zero output scale it changes the input, and keeps the shape.
  for (auto& p : block->named_parameters()) {
    if (p.key() == "out_bn.weight") p.value().fill_(1.0);
  }
  const torch::Tensor y = block->forward(x);
  EXPECT_EQ(Shape(y), Shape(x));
  EXPECT_FALSE(torch::allclose(y, x));
}

TEST(AnchorGenerator, CentresSizesAndOrder) {
  AnchorGenerator gen({16, 32}, {0.5, 2.0}, {4, 8});
  const std::vector<torch::Tensor> a = gen.Generate({torch::zeros({1, 1, 2, 3}), torch::zeros({1, 1, 1, 2})});
  ASSERT_EQ(Shape(a[0]), (std::vector<int64_t>{2 * 3 * 2, 4}));
  ASSERT_EQ(Shape(a[1]), (std::vector<int64_t>{2 * 2, 4}));
  // Row 0, column 1, ratio 0.5 (h/w): centre (6, 2), w = 16/sqrt(0.5), h = 16·sqrt(0.5).
  const torch::Tensor b = a[0][2];
  EXPECT_NEAR(((b[0] + b[2]) / 2).item<double>(), 6.0, 1e-5);
  EXPECT_NEAR(((b[1] + b[3]) / 2).item<double>(), 2.0, 1e-5);
  EXPECT_NEAR((b[2] - b[0]).item<double>(), 16 / std::sqrt(0.5), 1e-4);
  EXPECT_NEAR((b[3] - b[1]).item<double>(), 16 * std::sqrt(0.5), 1e-4);
  EXPECT_THROW(AnchorGenerator({16}, {1.0}, {4, 8}), std::invalid_argument);
}

TEST(GraspTargets, BoxesAndAngleClassesRoundTrip) {
  const std::vector<Grasp> grasps{{40, 30, 20, 10, DegToRad(-85)}, {10, 12, 8, 4, DegToRad(44)}};
  const GraspTargets t = GraspsToTargets(grasps, 18, torch::kCPU);
  EXPECT_TRUE(torch::allclose(t.boxes, torch::tensor({30.f, 25.f, 50.f, 35.f, 6.f, 10.f, 14.f, 14.f}).view({2, 4})));
  EXPECT_EQ(t.labels[0].item<int64_t>(), 1);
  EXPECT_EQ(t.labels[1].item<int64_t>(), 14);  // bin 13 covers [40°, 50°)
  RawDetections d{t.boxes, torch::tensor({0.9f, 0.5f}), t.labels - 1};
  const std::vector<Grasp> back = DetectionsToGrasps(d, 18);
  ASSERT_EQ(back.size(), 2u);
  EXPECT_NEAR(back[1].x, 10, 1e-5);
  EXPECT_NEAR(back[1].w, 8, 1e-5);
  EXPECT_NEAR(RadToDeg(back[1].theta), 45, 1e-9);
  EXPECT_NEAR(back[0].score, 0.9, 1e-6);
  EXPECT_EQ(GraspsToTargets({}, 18, torch::kCPU).boxes.size(0), 0);
}

TEST(GraspRcnn, LossesAreFiniteAndDetectionsRanked) {
  torch::manual_seed(0);
  for (PyramidKind kind : {PyramidKind::kFpn, PyramidKind::kAfpn}) {
    ModelConfig c = TinyConfig();
    c.pyramid = kind;
    GraspRcnn model(c);
    model->train();
    const torch::Tensor images = torch::randn({2, 3, 64, 96});
    std::vector<GraspTargets> targets{GraspsToTargets({{40, 30, 20, 10, 0.3}, {60, 20, 16, 8, -1.0}}, 18, torch::kCPU),
                                      GraspsToTargets({}, 18, torch::kCPU)};
    const GraspLosses l = model->Losses(images, targets);
    for (const torch::Tensor& t : {l.rpn_objectness, l.rpn_box, l.head_class, l.head_box}) {
      EXPECT_TRUE(std::isfinite(t.item<double>())) << ToString(kind);
    }
    l.Total().backward();
    int with_grad = 0;
    for (const torch::Tensor& p : model->parameters()) with_grad += p.grad().defined() && p.grad().abs().sum().item<double>() > 0;
    EXPECT_GT(with_grad, 0);
    EXPECT_THROW(model->Losses(images, {targets[0]}), std::invalid_argument);

    model->eval();
    torch::NoGradGuard no_grad;
    const std::vector<RawDetections> d = model->Detect(images);
    ASSERT_EQ(d.size(), 2u);
    for (const RawDetections& r : d) {
      EXPECT_LE(r.scores.size(0), c.detections_per_image);
      if (r.scores.size(0) > 1) {
        EXPECT_TRUE(torch::all(r.scores.slice(0, 0, -1) >= r.scores.slice(0, 1)).item<bool>());
      }
      if (r.boxes.size(0) > 0) {
        EXPECT_GE(r.boxes.min().item<double>(), 0.0);
        EXPECT_LE(r.boxes.select(1, 2).max().item<double>(), 96.0);
        EXPECT_TRUE(torch::all((r.bins >= 0) & (r.bins < 18)).item<bool>());
      }
    }
    // Each image of a batch gets what it gets alone (the head pads every image's proposals to one
    // count; the bookkeeping must slice each image's own rows back out).
    for (int64_t i = 0; i < 2; ++i) {
      const RawDetections alone = model->Detect(images.narrow(0, i, 1))[0];
      ASSERT_EQ(alone.scores.size(0), d[i].scores.size(0)) << "image " << i;
      if (alone.scores.size(0) == 0) continue;
      EXPECT_TRUE(torch::allclose(std::get<0>(alone.scores.sort()), std::get<0>(d[i].scores.sort()), 1e-3, 1e-5))
          << "image " << i;
      EXPECT_NEAR(alone.boxes.sum().item<double>(), d[i].boxes.sum().item<double>(),
                  1e-3 * (1.0 + std::abs(alone.boxes.sum().item<double>())))
          << "image " << i;
    }
    const PyramidFeatures f = model->Features(images);
    EXPECT_EQ(f.strides, (std::vector<int>{4, 8, 16, 32}));
    EXPECT_EQ(Shape(f.maps[0]), (std::vector<int64_t>{2, 16, 16, 24}));
  }
}

// The R-CenterNet head on its own backbone (issue 12 item 4): its map is on P2's grid, its loss
// trains its backbone and never the shared one, and the shared head's loss trains both.
TEST(GraspRcnn, CenterHeadOnItsOwnBackboneKeepsItsLossOffTheSharedFeatures) {
  torch::manual_seed(1);
  for (int own : {0, 16}) {
    SCOPED_TRACE("center_backbone_channels " + std::to_string(own));
    ModelConfig c = TinyConfig();
    c.center_channels = 8;
    c.center_backbone_channels = own;
    GraspRcnn model(c);
    model->train();
    const torch::Tensor images = torch::randn({2, 3, 66, 98});  // not a multiple of 16 either
    const std::vector<GraspTargets> targets{GraspsToTargets({{40, 30, 20, 10, 0.3}}, 18, torch::kCPU),
                                            GraspsToTargets({{50, 30, 20, 10, 1.0}}, 18, torch::kCPU)};
    std::vector<ObjectTargets> objects(2);
    for (ObjectTargets& o : objects) {
      o.has_mask = true;
      o.mask = torch::zeros({66, 98});
      o.boxes = {RotatedBox{45, 30, 40, 12, 0.2, 0}};
    }
    const GraspLosses l = model->Losses(images, targets, &objects);
    ASSERT_TRUE(std::isfinite(l.center.item<double>()));
    l.center.backward();
    double shared = 0, own_grad = 0;
    for (const auto& p : model->named_parameters()) {
      const double g = p.value().grad().defined() ? p.value().grad().abs().sum().item<double>() : 0.0;
      if (p.key().rfind("backbone.", 0) == 0 || p.key().rfind("pyramid.", 0) == 0) shared += g;
      if (p.key().rfind("center_backbone.", 0) == 0) own_grad += g;
    }
    if (own > 0) {
      EXPECT_EQ(shared, 0.0);
      EXPECT_GT(own_grad, 0.0);
    } else {
      EXPECT_GT(shared, 0.0);
    }
    model->eval();
    torch::NoGradGuard no_grad;
    EXPECT_EQ(model->Detect(images).size(), 2u);  // the boxes decode on P2's stride
  }
  ModelConfig bad = TinyConfig();
  bad.center_channels = 0;
  bad.center_backbone_channels = 16;
  EXPECT_NE(ErrorOf<std::invalid_argument>([&] { bad.Validate(); }).find("center_backbone_channels"),
            std::string::npos);
  bad.center_channels = 8;
  bad.center_backbone_channels = 4;
  EXPECT_NE(ErrorOf<std::invalid_argument>([&] { bad.Validate(); }).find("center_backbone_channels"),
            std::string::npos);
}

TEST(Checkpoint, RoundTripGivesIdenticalOutputs) {
  test::TempDir dir;
  torch::manual_seed(1);
  GraspRcnn model(TinyConfig());
  // Move the BN running statistics away from their initial values, so buffers are tested too.
  model->train();
  {
    torch::NoGradGuard no_grad;
    model->Features(torch::randn({2, 3, 64, 96}) * 3 + 1);
  }
  model->eval();
  const auto path = dir.path() / "m.pt";
  SaveCheckpoint(path, model);
  LoadedCheckpoint loaded = LoadCheckpoint(path);
  EXPECT_FALSE(loaded.state.has_value());
  EXPECT_EQ(ToJson(loaded.model->config()), ToJson(model->config()));
  torch::NoGradGuard no_grad;
  const torch::Tensor x = torch::randn({1, 3, 64, 96});
  const PyramidFeatures a = model->Features(x), b = loaded.model->Features(x);
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(torch::equal(a.maps[i], b.maps[i])) << "level " << i;
  const RawDetections da = model->Detect(x)[0], db = loaded.model->Detect(x)[0];
  EXPECT_TRUE(torch::equal(da.boxes, db.boxes));
  EXPECT_TRUE(torch::equal(da.scores, db.scores));
  EXPECT_TRUE(torch::equal(da.bins, db.bins));
  EXPECT_EQ(ReadCheckpointConfig(path).backbone_width, 0.125);
}

TEST(Checkpoint, ExportedHalfModelIsSmallerAndAgrees) {
  test::TempDir dir;
  torch::manual_seed(4);
  GraspRcnn model(TinyConfig());
  model->eval();
  torch::optim::SGD optimizer(model->parameters(), torch::optim::SGDOptions(0.01).momentum(0.9));
  TrainState state;
  SaveCheckpoint(dir.path() / "train.pt", model, &state, &optimizer);
  ExportModel(dir.path() / "train.pt", dir.path() / "model.pt", /*half=*/true);
  EXPECT_LT(std::filesystem::file_size(dir.path() / "model.pt"), std::filesystem::file_size(dir.path() / "train.pt") * 0.6);
  LoadedCheckpoint loaded = LoadCheckpoint(dir.path() / "model.pt");
  EXPECT_FALSE(loaded.state.has_value());
  for (const torch::Tensor& p : loaded.model->parameters()) ASSERT_EQ(p.scalar_type(), torch::kFloat32);
  torch::NoGradGuard no_grad;
  const torch::Tensor x = torch::randn({1, 3, 64, 96});
  const torch::Tensor a = model->Features(x).maps[2], b = loaded.model->Features(x).maps[2];
  EXPECT_LT((a - b).abs().max().item<double>(), 0.02 * (a.abs().max().item<double>() + 1e-6));
}

// An inference edit applies to the stored configuration in the one read; one that would change
// the architecture is refused, naming the field, in every build type.
TEST(Checkpoint, InferenceEditAppliesAndMayNotChangeTheArchitecture) {
  test::TempDir dir;
  GraspRcnn model(TinyConfig());
  const auto path = dir.path() / "m.pt";
  SaveCheckpoint(path, model);
  const LoadedCheckpoint edited =
      LoadCheckpoint(path, torch::kCPU, [](ModelConfig& c) { c.rpn_post_nms_test = 7; });
  EXPECT_EQ(edited.model->config().rpn_post_nms_test, 7);
  const std::string e = ErrorOf<std::invalid_argument>(
      [&] { LoadCheckpoint(path, torch::kCPU, [](ModelConfig& c) { c.backbone_depth = 34; }); });
  EXPECT_NE(e.find("may not change the architecture"), std::string::npos) << e;
  EXPECT_NE(e.find("backbone_depth"), std::string::npos) << e;
}

TEST(Checkpoint, MismatchedConfigurationIsAClearError) {
  test::TempDir dir;
  GraspRcnn model(TinyConfig());
  const auto path = dir.path() / "m.pt";
  SaveCheckpoint(path, model);
  ModelConfig other = TinyConfig();
  other.backbone_depth = 34;
  other.pyramid = PyramidKind::kFpn;
  GraspRcnn target(other);
  try {
    LoadWeightsInto(target, path);
    FAIL() << "expected DataError";
  } catch (const DataError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("does not match the model"), std::string::npos) << msg;
    EXPECT_NE(msg.find("backbone_depth: 18 vs 34"), std::string::npos) << msg;
    EXPECT_NE(msg.find("pyramid: \"afpn\" vs \"fpn\""), std::string::npos) << msg;
  }
  // Inference-only parameters may differ.
  ModelConfig compatible = TinyConfig();
  compatible.rpn_post_nms_test = 5;
  GraspRcnn ok(compatible);
  EXPECT_NO_THROW(LoadWeightsInto(ok, path));
  // Not a checkpoint at all / missing.
  std::ofstream(dir.path() / "junk.pt") << "not a checkpoint";
  EXPECT_THROW(LoadCheckpoint(dir.path() / "junk.pt"), DataError);
  EXPECT_THROW(LoadCheckpoint(dir.path() / "missing.pt"), DataError);
  EXPECT_THROW(CreateGraspDetector(dir.path() / "missing.pt"), DataError);
}

void WriteBytes(const std::filesystem::path& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

// Issue 14 row 4: 4 KB of flipped bytes loaded as garbage weights (accuracy 0, no grasps).
TEST(Checkpoint, FlippedBytesAndTruncationAreCorrupt) {
  test::TempDir dir;
  torch::manual_seed(2);
  GraspRcnn model(TinyConfig());
  const auto good = dir.path() / "good.pt";
  SaveCheckpoint(good, model);
  const std::string bytes = ReadFileToString(good);
  ASSERT_GT(bytes.size(), 64u * 1024);

  std::string flipped = bytes;
  for (size_t i = bytes.size() / 2; i < bytes.size() / 2 + 4096; ++i) flipped[i] = static_cast<char>(~flipped[i]);
  const auto bad = dir.path() / "flipped.pt";
  WriteBytes(bad, flipped);
  for (const std::string& e : {ErrorOf<DataError>([&] { LoadCheckpoint(bad); }), ErrorOf<DataError>([&] { ReadCheckpointConfig(bad); }),
                               ErrorOf<DataError>([&] { CreateGraspDetector(bad); })}) {
    EXPECT_EQ(e.rfind(bad.string() + ": corrupt checkpoint (entry ", 0), 0u) << e;
    EXPECT_NE(e.find("fails its CRC check)"), std::string::npos) << e;
  }

  const auto cut = dir.path() / "truncated.pt";
  WriteBytes(cut, bytes.substr(0, bytes.size() / 2));
  const std::string e = ErrorOf<DataError>([&] { LoadCheckpoint(cut); });
  EXPECT_EQ(e.rfind(cut.string() + ": corrupt checkpoint (truncated", 0), 0u) << e;
  WriteBytes(cut, bytes.substr(0, bytes.size() - 10));  // the end record cut in half
  EXPECT_NE(ErrorOf<DataError>([&] { LoadCheckpoint(cut); }).find("corrupt checkpoint"), std::string::npos);
  WriteBytes(cut, "");
  EXPECT_NE(ErrorOf<DataError>([&] { LoadCheckpoint(cut); }).find("not a LibTorch archive"), std::string::npos);
}

// No single flipped byte gives a silent wrong answer: the load fails with a DataError, or the
// byte was outside what the weights are read from and the model is the same.
TEST(Checkpoint, ASingleFlippedByteFailsOrChangesNothing) {
  test::TempDir dir;
  torch::manual_seed(3);
  GraspRcnn model(TinyConfig());
  const auto good = dir.path() / "good.pt";
  SaveCheckpoint(good, model);
  const std::string bytes = ReadFileToString(good);
  std::mt19937 rng(14);
  const auto bad = dir.path() / "bad.pt";
  int rejected = 0;
  for (int trial = 0; trial < 40; ++trial) {
    // Half the flips in the last 4 KB: the zip directory and the small records.
    const size_t lo = trial % 2 ? 0 : bytes.size() - std::min<size_t>(bytes.size(), 4096);
    const size_t at = lo + rng() % (bytes.size() - lo);
    std::string b = bytes;
    b[at] = static_cast<char>(b[at] ^ (1 + rng() % 255));
    WriteBytes(bad, b);
    try {
      LoadedCheckpoint loaded = LoadCheckpoint(bad);
      const auto p = model->named_parameters(), q = loaded.model->named_parameters();
      ASSERT_EQ(p.size(), q.size()) << "byte " << at;
      for (size_t i = 0; i < p.size(); ++i) ASSERT_TRUE(torch::equal(p[i].value(), q[i].value())) << "byte " << at;
    } catch (const DataError&) {
      ++rejected;
    }
  }
  EXPECT_GT(rejected, 20);
}

TEST(Checkpoint, NonFiniteWeightIsCorrupt) {
  test::TempDir dir;
  GraspRcnn model(TinyConfig());
  {
    torch::NoGradGuard no_grad;
    model->named_parameters().begin()->value().view(-1)[0] = std::numeric_limits<float>::quiet_NaN();
  }
  const auto path = dir.path() / "nan.pt";
  SaveCheckpoint(path, model);  // a valid archive of a diverged model
  const std::string e = ErrorOf<DataError>([&] { LoadCheckpoint(path); });
  EXPECT_EQ(e.rfind(path.string() + ": corrupt checkpoint (weight ", 0), 0u) << e;
  EXPECT_NE(e.find("is not finite"), std::string::npos) << e;
}

// Issue 14 row 11: a run killed mid-write left NAME.tmp-N beside the checkpoint forever.
TEST(Checkpoint, SaveRemovesTemporariesOfKilledWriters) {
  test::TempDir dir;
  GraspRcnn model(TinyConfig());
  const auto path = dir.path() / "m.pt";
  const auto stale = dir.path() / "m.pt.tmp-999999999-1";  // above any pid_max: no such process
  std::ofstream(stale) << "half a checkpoint";
  SaveCheckpoint(path, model);
  EXPECT_FALSE(std::filesystem::exists(stale));
  int files = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir.path())) ++files;
  EXPECT_EQ(files, 1);
}

// An untrained tiny detector (seed 2) that keeps every candidate, saved as DIR/m.pt.
void SaveUntrainedDetector(const std::filesystem::path& dir) {
  torch::manual_seed(2);
  ModelConfig c = TinyConfig();
  c.head_score_threshold = 0.0;
  GraspRcnn model(c);
  SaveCheckpoint(dir / "m.pt", model);
}

TEST(GraspDetector, ReturnsRankedGraspsInOriginalPixels) {
  test::TempDir dir;
  SaveUntrainedDetector(dir.path());
  DetectorOptions options;
  options.threads = 1;
  options.max_detections = 7;
  const std::unique_ptr<GraspDetector> detector = CreateGraspDetector(dir.path() / "m.pt", options);
  EXPECT_NE(detector->Describe().find("ResNet-18"), std::string::npos);
  cv::Mat image(480, 640, CV_8UC3);
  cv::randu(image, 0, 255);
  DetectionTiming timing;
  const std::vector<Grasp> grasps = detector->DetectTimed(image, &timing);
  EXPECT_LE(grasps.size(), 7u);
  EXPECT_GT(timing.total_ms, 0.0);
  EXPECT_GE(timing.total_ms, timing.model_ms);
  for (size_t i = 0; i < grasps.size(); ++i) {
    EXPECT_GE(grasps[i].x, 0.0);
    EXPECT_LE(grasps[i].x, 640.0);
    EXPECT_LE(grasps[i].y, 480.0);
    if (i > 0) {
      EXPECT_GE(grasps[i - 1].score, grasps[i].score);
    }
  }
  EXPECT_THROW(detector->Detect(cv::Mat()), std::invalid_argument);
  EXPECT_THROW(detector->Detect(cv::Mat(10, 10, CV_8UC1)), std::invalid_argument);
  DetectorOptions bad;
  bad.device = "cuda:7";
  if (!torch::cuda::is_available()) {
    EXPECT_THROW(CreateGraspDetector(dir.path() / "m.pt", bad), std::invalid_argument);
  }
  bad.device = "gpu";
  EXPECT_THROW(CreateGraspDetector(dir.path() / "m.pt", bad), std::invalid_argument);
}

}  // namespace
}  // namespace graspkit::nets
