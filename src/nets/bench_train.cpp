#include "graspkit/nets/bench_train.h"

#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>
#include <random>

#include "graspkit/core/error.h"
#include "graspkit/core/text.h"
#include "graspkit/nets/letterbox.h"
#include "nets/grasp_rcnn.h"
#include "nets/image_tensor.h"

namespace graspkit::nets {

void TrainBenchParams::Validate() const {
  GRASPKIT_CHECK_ARG(iterations >= 1, "timed iterations must be >= 1, got ", iterations);
  GRASPKIT_CHECK_ARG(batch >= 1, "batch must be >= 1, got ", batch);
  GRASPKIT_CHECK_ARG(threads >= 1 && threads <= 256, "threads must be in [1, 256], got ", threads);
}

namespace {

using Clock = std::chrono::steady_clock;

struct Batch {
  torch::Tensor images;  // N×3×H×W, normalised
  std::vector<GraspTargets> targets;
};

// Seeded 640×480 images with three grasps each, letterboxed (no augmentation) onto the canvas.
Batch SyntheticBatch(const ModelConfig& config, int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const cv::Size canvas(config.input_width, config.input_height);
  AugmentConfig plain;
  plain.enabled = false;
  const PixelNormalization norm = PixelNormalizationOf(config);
  cv::theRNG().state = seed;
  Batch b;
  std::vector<torch::Tensor> images;
  for (int i = 0; i < n; ++i) {
    cv::Mat bgr(480, 640, CV_8UC3);
    cv::randu(bgr, 0, 255);
    std::vector<Grasp> grasps;
    for (int g = 0; g < 3; ++g) {
      Grasp grasp;
      grasp.x = 200 + 240 * u(rng);
      grasp.y = 150 + 180 * u(rng);
      grasp.w = 40 + 40 * u(rng);
      grasp.h = 15 + 15 * u(rng);
      grasp.theta = -M_PI / 2 + M_PI * u(rng);
      grasps.push_back(grasp);
    }
    const CanvasSample s = AugmentToCanvas(bgr, grasps, canvas, plain, FillColour(config), rng);
    images.push_back(BgrImageToTensor(s.bgr, norm));
    b.targets.push_back(GraspsToTargets(s.grasps, config.angle_bins, torch::kCPU));
  }
  b.images = torch::stack(images);
  return b;
}

std::string Describe(const ModelConfig& c) {
  std::string out;
  Appendf(&out, "ResNet-%d x%g, %s %d, head %d, canvas %dx%d", c.backbone_depth, c.backbone_width,
          c.pyramid == PyramidKind::kAfpn ? "AFPN" : "FPN", c.pyramid_channels, c.head_hidden, c.input_width,
          c.input_height);
  return out;
}

}  // namespace

TrainBenchResult BenchTrain(const ModelConfig& config, const TrainBenchParams& params) {
  config.Validate();
  params.Validate();
  at::set_num_threads(params.threads);
  const Batch batch = SyntheticBatch(config, params.batch, params.seed);
  torch::manual_seed(params.seed);
  GraspRcnn model(config);
  model->train();
  torch::optim::SGD optimizer(model->parameters(), torch::optim::SGDOptions(0.001).momentum(0.9).weight_decay(1e-4));
  const auto step = [&] {
    optimizer.zero_grad();
    model->Losses(batch.images, batch.targets).Total(0.0, 0.0).backward();
    optimizer.step();
  };
  torch::manual_seed(params.seed + 1);
  step();  // warm-up
  std::vector<double> ms;
  for (int i = 0; i < params.iterations; ++i) {
    const auto t0 = Clock::now();
    step();
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  }
  TrainBenchResult out;
  out.step_ms = Summarize(ms);
  out.model = Describe(config);
  out.canvas_width = config.input_width;
  out.canvas_height = config.input_height;
  out.iterations = params.iterations;
  out.batch = params.batch;
  out.threads = params.threads;
  return out;
}

namespace {
std::string SizeText(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }
}  // namespace

nlohmann::json BenchTrainJson(const TrainBenchResult& r) {
  return {{"model", r.model},
          {"image", SizeText(r.image_width, r.image_height)},
          {"canvas", SizeText(r.canvas_width, r.canvas_height)},
          {"batch", r.batch},
          {"threads", r.threads},
          {"iterations", r.iterations},
          {"step_ms", {{"median", r.step_ms.median}, {"mean", r.step_ms.mean}, {"min", r.step_ms.min}}}};
}

std::string FormatBenchTrainReport(const TrainBenchResult& r) {
  std::string out;
  Appendf(&out, "%s\ntraining step (forward, backward, SGD): batch %d of %s images, %d threads, %d steps\n",
          r.model.c_str(), r.batch, SizeText(r.image_width, r.image_height).c_str(), r.threads, r.iterations);
  Appendf(&out, "median %.1f ms, min %.1f ms per step\n", r.step_ms.median, r.step_ms.min);
  return out;
}

}  // namespace graspkit::nets
