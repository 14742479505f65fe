#include "graspkit/nets/bench_train.h"

#include <ATen/autocast_mode.h>
#include <torch/torch.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <nlohmann/json.hpp>
#include <random>
#include <set>

#include "graspkit/core/error.h"
#include "graspkit/core/text.h"
#include "graspkit/nets/letterbox.h"
#include "nets/grasp_rcnn.h"
#include "nets/image_tensor.h"

namespace graspkit::nets {

const std::vector<std::string>& TrainBenchVariantNames() {
  static const std::vector<std::string> names{"baseline", "channels-last", "bf16"};
  return names;
}

std::vector<std::string> ParseTrainBenchVariants(const std::string& list) {
  std::vector<std::string> out;
  std::set<std::string> seen;
  std::size_t start = 0;
  while (start <= list.size()) {
    const std::size_t comma = std::min(list.find(',', start), list.size());
    const std::string name = list.substr(start, comma - start);
    const auto& known = TrainBenchVariantNames();
    GRASPKIT_CHECK_ARG(std::find(known.begin(), known.end(), name) != known.end(), "unknown variant '", name,
                       "' in '", list, "' (expected baseline, channels-last or bf16)");
    GRASPKIT_CHECK_ARG(seen.insert(name).second, "variant '", name, "' given twice in '", list, "'");
    out.push_back(name);
    start = comma + 1;
  }
  return out;
}

void TrainBenchParams::Validate() const {
  GRASPKIT_CHECK_ARG(iterations >= 1, "timed iterations must be >= 1, got ", iterations);
  GRASPKIT_CHECK_ARG(batch >= 1, "batch must be >= 1, got ", batch);
  GRASPKIT_CHECK_ARG(threads >= 1 && threads <= 256, "threads must be in [1, 256], got ", threads);
  GRASPKIT_CHECK_ARG(!variants.empty(), "bench train needs at least one variant");
  std::string list;
  for (const std::string& v : variants) list += (list.empty() ? "" : ",") + v;
  ParseTrainBenchVariants(list);
}

namespace {

using Clock = std::chrono::steady_clock;

// CPU autocast to bfloat16 for the guard's lifetime (the C++ side of torch.autocast("cpu")).
class CpuBf16Autocast {
 public:
  CpuBf16Autocast()
      : was_enabled_(at::autocast::is_cpu_enabled()), was_dtype_(at::autocast::get_autocast_cpu_dtype()) {
    at::autocast::set_cpu_enabled(true);
    at::autocast::set_autocast_cpu_dtype(at::kBFloat16);
    at::autocast::increment_nesting();
  }
  ~CpuBf16Autocast() {
    if (at::autocast::decrement_nesting() == 0) at::autocast::clear_cache();
    at::autocast::set_cpu_enabled(was_enabled_);
    at::autocast::set_autocast_cpu_dtype(was_dtype_);
  }
  CpuBf16Autocast(const CpuBf16Autocast&) = delete;
  CpuBf16Autocast& operator=(const CpuBf16Autocast&) = delete;

 private:
  bool was_enabled_;
  at::ScalarType was_dtype_;
};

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
  PixelNormalization norm;
  for (int k = 0; k < 3; ++k) {
    norm.mean[k] = config.pixel_mean[k];
    norm.std[k] = config.pixel_std[k];
  }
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

// One variant's detector, optimiser and input.
struct Runner {
  std::string name;
  std::unique_ptr<GraspRcnn> model;
  std::unique_ptr<torch::optim::SGD> optimizer;
  torch::Tensor images;
  std::vector<double> ms;
  std::string error;

  void Step(const std::vector<GraspTargets>& targets) {
    optimizer->zero_grad();
    torch::Tensor total;
    {
      std::unique_ptr<CpuBf16Autocast> autocast;
      if (name == "bf16") autocast = std::make_unique<CpuBf16Autocast>();
      total = (*model)->Losses(images, targets).Total(0.0, 0.0);
    }
    total.backward();
    optimizer->step();
  }
};

std::string Describe(const ModelConfig& c) {
  std::string out;
  Appendf(&out, "ResNet-%d x%g, %s %d, head %d, canvas %dx%d", c.backbone_depth, c.backbone_width,
          c.pyramid == PyramidKind::kAfpn ? "AFPN" : "FPN", c.pyramid_channels, c.head_hidden, c.input_width,
          c.input_height);
  return out;
}

std::string CpuBf16() {
  __builtin_cpu_init();
  if (__builtin_cpu_supports("amx-bf16")) return "amx_bf16";
  if (__builtin_cpu_supports("avx512bf16")) return "avx512_bf16";
  return "none (bf16 is emulated)";
}

}  // namespace

TrainBenchResult BenchTrain(const ModelConfig& config, const TrainBenchParams& params) {
  config.Validate();
  params.Validate();
  at::set_num_threads(params.threads);
  const Batch batch = SyntheticBatch(config, params.batch, params.seed);

  std::vector<Runner> runners;
  for (const std::string& name : params.variants) {
    Runner r;
    r.name = name;
    try {
      torch::manual_seed(params.seed);
      r.model = std::make_unique<GraspRcnn>(config);
      (*r.model)->train();
      r.images = batch.images;
      if (name == "channels-last") {
        for (auto& p : (*r.model)->parameters()) {  // float32 still; only the layout of 4-d weights changes
          if (p.dim() == 4) p.set_data(p.contiguous(torch::MemoryFormat::ChannelsLast));
        }
        r.images = batch.images.contiguous(torch::MemoryFormat::ChannelsLast);
      }
      r.optimizer = std::make_unique<torch::optim::SGD>(
          (*r.model)->parameters(), torch::optim::SGDOptions(0.001).momentum(0.9).weight_decay(1e-4));
      torch::manual_seed(params.seed + 1);
      r.Step(batch.targets);  // warm-up
    } catch (const std::exception& e) {
      r.error = e.what();
    }
    runners.push_back(std::move(r));
  }
  for (int i = 0; i < params.iterations; ++i) {
    for (Runner& r : runners) {
      if (!r.error.empty()) continue;
      try {
        torch::manual_seed(params.seed + 2 + i);  // the same proposal sampling in every variant
        const auto t0 = Clock::now();
        r.Step(batch.targets);
        r.ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
      } catch (const std::exception& e) {
        r.error = e.what();
      }
    }
  }

  TrainBenchResult out;
  out.model = Describe(config);
  out.canvas_width = config.input_width;
  out.canvas_height = config.input_height;
  out.iterations = params.iterations;
  out.batch = params.batch;
  out.threads = params.threads;
  out.cpu_bf16 = CpuBf16();
  double baseline = 0;
  for (const Runner& r : runners) {
    TrainVariantResult v;
    v.name = r.name;
    v.ok = r.error.empty();
    v.error = r.error;
    if (v.ok) v.step_ms = Summarize(r.ms);
    if (v.ok && r.name == "baseline") baseline = v.step_ms.median;
    out.variants.push_back(v);
  }
  for (TrainVariantResult& v : out.variants) {
    if (v.ok && baseline > 0) v.ratio_to_baseline = v.step_ms.median / baseline;
  }
  return out;
}

namespace {
std::string SizeText(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }
}  // namespace

nlohmann::json BenchTrainJson(const TrainBenchResult& r) {
  nlohmann::json variants = nlohmann::json::array();
  for (const TrainVariantResult& v : r.variants) {
    variants.push_back({{"name", v.name},
                        {"ok", v.ok},
                        {"error", v.ok ? nlohmann::json(nullptr) : nlohmann::json(v.error)},
                        {"step_ms", v.ok ? nlohmann::json{{"median", v.step_ms.median},
                                                          {"mean", v.step_ms.mean},
                                                          {"min", v.step_ms.min}}
                                         : nlohmann::json(nullptr)},
                        {"ratio_to_baseline", v.ratio_to_baseline > 0 ? nlohmann::json(v.ratio_to_baseline)
                                                                      : nlohmann::json(nullptr)}});
  }
  return {{"model", r.model},
          {"image", SizeText(r.image_width, r.image_height)},
          {"canvas", SizeText(r.canvas_width, r.canvas_height)},
          {"batch", r.batch},
          {"threads", r.threads},
          {"iterations", r.iterations},
          {"cpu_bf16", r.cpu_bf16},
          {"variants", variants}};
}

std::string FormatBenchTrainReport(const TrainBenchResult& r) {
  std::string out;
  Appendf(&out,
          "%s\ntraining step (forward, backward, SGD): batch %d of %s images, %d threads, %d rounds, "
          "cpu bf16: %s\n",
          r.model.c_str(), r.batch, SizeText(r.image_width, r.image_height).c_str(), r.threads, r.iterations,
          r.cpu_bf16.c_str());
  Appendf(&out, "%-16s %12s %12s %10s\n", "variant", "median ms", "min ms", "/ baseline");
  for (const TrainVariantResult& v : r.variants) {
    if (!v.ok) {
      Appendf(&out, "%-16s failed: %s\n", v.name.c_str(), v.error.c_str());
      continue;
    }
    Appendf(&out, "%-16s %12.1f %12.1f", v.name.c_str(), v.step_ms.median, v.step_ms.min);
    if (v.ratio_to_baseline > 0) {
      Appendf(&out, " %10.3f\n", v.ratio_to_baseline);
    } else {
      Appendf(&out, " %10s\n", "-");
    }
  }
  return out;
}

}  // namespace graspkit::nets
