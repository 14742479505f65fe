// The training loop (train.h).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <stdexcept>

#include <torch/torch.h>

#include "graspkit/core/error.h"
#include "graspkit/core/rectangle_metric.h"
#include "nets/checkpoint.h"
#include "nets/image_tensor.h"
#include "nets/torchvision_resnet.h"
#include "graspkit/nets/grasp_detector.h"
#include "graspkit/nets/letterbox.h"
#include "graspkit/nets/train.h"
#include "graspkit/vision/object_masks.h"

namespace graspkit::nets {
namespace {

using Clock = std::chrono::steady_clock;
double SecondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// splitmix64: decorrelated seeds for (run seed, epoch or step).
std::uint64_t Mix(std::uint64_t a, std::uint64_t b) {
  std::uint64_t z = a + 0x9E3779B97F4A7C15ull * (b + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// The epoch's order of the training images: our own Fisher–Yates (std::shuffle is
// implementation-defined), so a seed gives the same run everywhere.
std::vector<int> EpochOrder(int n, std::uint64_t seed, int epoch) {
  std::vector<int> order(n);
  for (int i = 0; i < n; ++i) order[i] = i;
  std::mt19937_64 rng(Mix(seed, 1000003ull + epoch));
  for (int i = n - 1; i > 0; --i) {
    const int j = static_cast<int>(rng() % static_cast<std::uint64_t>(i + 1));
    std::swap(order[i], order[j]);
  }
  return order;
}

double LearningRate(const TrainConfig& c, std::int64_t step, std::int64_t total) {
  double lr = c.lr;
  const double progress = total > 0 ? static_cast<double>(step) / total : 0.0;
  switch (c.schedule) {
    case LrSchedule::kCosine:
      lr *= 0.5 * (1.0 + std::cos(3.14159265358979323846 * progress));
      break;
    case LrSchedule::kStep:
      for (double s : c.lr_steps) {
        if (progress >= s) lr *= c.lr_gamma;
      }
      break;
    case LrSchedule::kConstant:
      break;
  }
  if (step < c.warmup_iters) {
    const double alpha = static_cast<double>(step) / c.warmup_iters;
    lr *= c.warmup_factor * (1.0 - alpha) + alpha;
  }
  return lr;
}

void SetLearningRate(torch::optim::SGD& optimizer, double lr) {
  for (auto& group : optimizer.param_groups()) static_cast<torch::optim::SGDOptions&>(group.options()).lr(lr);
}

LossValues Values(const GraspLosses& l, const TrainConfig& c) {
  LossValues v;
  v.rpn_objectness = l.rpn_objectness.item<double>();
  v.rpn_box = l.rpn_box.item<double>();
  v.head_class = l.head_class.item<double>();
  v.head_box = l.head_box.item<double>();
  v.segmentation = l.segmentation.item<double>();
  v.center = l.center.item<double>();
  v.total = l.Total(c.segmentation_weight, c.center_weight).item<double>();
  return v;
}

// The stage-2 targets of one augmented image: its instance masks moved onto the canvas with the
// pixels' own map, the object-vs-background mask, and each instance's minimum-area rotated box.
ObjectTargets ObjectTargetsOf(const LabeledImage& im, const CanvasSample& s, cv::Size canvas) {
  ObjectTargets t;
  if (im.object_labels.empty()) return t;
  const cv::Mat labels = WarpLabelsToCanvas(im.object_labels, s.image_to_canvas, canvas);
  cv::Mat binary;
  cv::compare(labels, 0, binary, cv::CMP_GT);
  binary.convertTo(binary, CV_32F, 1.0 / 255.0);
  t.has_mask = true;
  t.mask = torch::from_blob(binary.data, {canvas.height, canvas.width}, torch::kFloat32).clone();
  t.boxes = vision::ObjectBoxesOfLabels(labels);
  return t;
}

void Accumulate(LossValues& sum, const LossValues& v) {
  sum.total += v.total;
  sum.rpn_objectness += v.rpn_objectness;
  sum.rpn_box += v.rpn_box;
  sum.head_class += v.head_class;
  sum.head_box += v.head_box;
  sum.segmentation += v.segmentation;
  sum.center += v.center;
}

LossValues Scaled(LossValues v, double s) {
  v.total *= s;
  v.rpn_objectness *= s;
  v.rpn_box *= s;
  v.head_class *= s;
  v.head_box *= s;
  v.segmentation *= s;
  v.center *= s;
  return v;
}

RectangleMetricAccumulator MonitorAccuracy(GraspRcnn& model, const std::vector<LabeledImage>& images,
                                           torch::Device device, TrainObserver* observer) {
  RectangleMetricAccumulator acc;
  model->eval();
  int done = 0;
  for (const LabeledImage& image : images) {
    if (!image.grasps.empty()) {
      const std::vector<Grasp> ranked = DetectWithModel(model, image.bgr, device);
      acc.AddTop1(&ranked, image.grasps);  // the one top-1 rule (score, Evaluate, this)
    }
    if (observer) observer->OnMonitorProgress(++done, static_cast<int>(images.size()));
  }
  model->train();
  return acc;
}

}  // namespace

namespace {

TrainResult ResultOf(const TrainState& state, bool finished, bool interrupted = false) {
  TrainResult r;
  r.finished = finished;
  r.interrupted = interrupted;
  r.epochs_completed = state.epoch;
  r.steps = state.step;
  r.wall_s = state.wall_s;
  r.history = state.history;
  return r;
}

}  // namespace

void CheckInitWeights(const ModelConfig& model, const TrainConfig& train_config) {
  if (train_config.init_weights.empty()) return;
  const ModelConfig stored = ReadCheckpointConfig(train_config.init_weights);
  const std::vector<std::string> diffs = ArchitectureDifferences(stored, model);
  if (!diffs.empty()) {
    std::string list;
    for (const std::string& d : diffs) list += (list.empty() ? "" : ", ") + d;
    throw DataError("init weights " + train_config.init_weights + ": another architecture (checkpoint vs model): " +
                    list);
  }
}

TrainResult TrainDetector(const ModelConfig& model_config, const TrainConfig& config,
                          const std::vector<LabeledImage>& train, const std::vector<LabeledImage>& monitor,
                          const TrainRun& run, TrainObserver* observer) {
  model_config.Validate();
  config.Validate();
  GRASPKIT_CHECK_ARG(!train.empty(), "TrainDetector: the training set is empty");
  GRASPKIT_CHECK_ARG(!run.checkpoint.empty(), "TrainDetector: a checkpoint path is required");
  for (const LabeledImage& im : train) {
    GRASPKIT_CHECK_ARG(!im.bgr.empty() && im.bgr.type() == CV_8UC3, "TrainDetector: image ", im.name,
                       " is empty or not 8-bit BGR");
  }
  const torch::Device device = ParseDevice(config.device);
  if (!run.resume) CheckInitWeights(model_config, config);
  at::set_num_threads(config.threads);
  const auto t_start = Clock::now();

  torch::manual_seed(Mix(config.seed, 0));  // initial weights
  GraspRcnn model(model_config);
  TrainState state;
  state.config = config;
  std::error_code ec;
  const bool resuming = run.resume && std::filesystem::exists(run.checkpoint, ec);
  if (resuming) {
    LoadWeightsInto(model, run.checkpoint);
    LoadedCheckpoint stored = LoadCheckpoint(run.checkpoint);
    GRASPKIT_CHECK_DATA(stored.state.has_value(), "checkpoint ", run.checkpoint.string(),
                        ": has no training state to resume from");
    state = *stored.state;
    if (state.epoch >= config.epochs) {
      // Nothing left to do: report the stored run and leave its checkpoint untouched (rewriting it
      // would record the smaller epoch count as the run's own).
      return ResultOf(state, true);
    }
    state.config = config;
    state.finished = false;  // extended, or interrupted
  } else if (!config.init_weights.empty()) {
    LoadWeightsInto(model, config.init_weights);
  } else if (!config.backbone_weights.empty()) {
    LoadTorchvisionResNet(model_config, *model->backbone(), config.backbone_weights);
  }
  model->to(device);
  model->train();
  torch::optim::SGD optimizer(model->parameters(), torch::optim::SGDOptions(config.lr)
                                                       .momentum(config.momentum)
                                                       .weight_decay(config.weight_decay));
  if (resuming) LoadOptimizerState(optimizer, run.checkpoint, device);

  const int n = static_cast<int>(train.size());
  const int batch = std::min(config.batch_size, n);
  const int iterations = std::max(1, n / batch);  // the last partial batch is dropped
  const std::int64_t total_steps = static_cast<std::int64_t>(iterations) * config.epochs;
  const cv::Size canvas(model_config.input_width, model_config.input_height);
  const cv::Scalar fill = FillColour(model_config);
  const bool stage2 = model_config.segmentation_channels > 0 || model_config.center_channels > 0;
  PixelNormalization norm;
  for (int k = 0; k < 3; ++k) {
    norm.mean[k] = model_config.pixel_mean[k];
    norm.std[k] = model_config.pixel_std[k];
  }

  const double wall_at_start = state.wall_s;
  auto save = [&] {
    state.wall_s = wall_at_start + SecondsSince(t_start);
    SaveCheckpoint(run.checkpoint, model, &state, &optimizer);
    if (observer) observer->OnCheckpoint(run.checkpoint, state.step);
  };
  auto finish = [&](bool finished, bool interrupted = false) {
    state.finished = finished;
    save();
    return ResultOf(state, finished, interrupted);
  };
  auto stop_requested = [&] { return observer && observer->ShouldStop(); };

  const auto t_loop = Clock::now();
  std::int64_t steps_this_run = 0;
  int bad_steps = 0;
  for (int epoch = state.epoch; epoch < config.epochs; ++epoch) {
    const std::vector<int> order = EpochOrder(n, config.seed, epoch);
    LossValues epoch_sum;
    int epoch_count = 0;
    // Losses of the iterations done before a resume are not in the checkpoint: the epoch mean
    // then covers this invocation's iterations only.
    for (int it = state.iteration_in_epoch; it < iterations; ++it) {
      const std::int64_t step = static_cast<std::int64_t>(epoch) * iterations + it;
      std::mt19937_64 rng(Mix(config.seed, 2 * static_cast<std::uint64_t>(step) + 7));
      torch::manual_seed(Mix(config.seed, 2 * static_cast<std::uint64_t>(step) + 8));
      std::vector<torch::Tensor> images;
      std::vector<GraspTargets> targets;
      std::vector<ObjectTargets> objects;
      bool any_mask = false;
      for (int b = 0; b < batch; ++b) {
        const LabeledImage& im = train[order[(static_cast<size_t>(it) * batch + b) % n]];
        const CanvasSample s = AugmentToCanvas(im.bgr, im.grasps, canvas, config.augment, fill, rng);
        images.push_back(BgrImageToTensor(s.bgr, norm));
        targets.push_back(GraspsToTargets(s.grasps, model_config.angle_bins, device));
        objects.push_back(stage2 ? ObjectTargetsOf(im, s, canvas) : ObjectTargets{});
        any_mask = any_mask || objects.back().has_mask;
      }
      const double lr = LearningRate(config, step, total_steps);
      SetLearningRate(optimizer, lr);
      optimizer.zero_grad();
      const GraspLosses losses = model->Losses(torch::stack(images).to(device), targets, any_mask ? &objects : nullptr);
      const torch::Tensor total = losses.Total(config.segmentation_weight, config.center_weight);
      const LossValues v = Values(losses, config);
      if (!std::isfinite(v.total)) {
        if (++bad_steps > 5) {
          throw std::runtime_error("training diverged: the loss was not finite for 6 iterations in a row (step " +
                                   std::to_string(step + 1) + ", lr " + std::to_string(lr) +
                                   "); lower --lr or raise --warmup-iters");
        }
      } else {
        bad_steps = 0;
        total.backward();
        if (config.clip_grad_norm > 0) torch::nn::utils::clip_grad_norm_(model->parameters(), config.clip_grad_norm);
        optimizer.step();
        Accumulate(epoch_sum, v);
        ++epoch_count;
      }
      state.iteration_in_epoch = it + 1;
      state.step = step + 1;
      ++steps_this_run;
      const double loop_s = SecondsSince(t_loop);
      if (observer) {
        IterationReport r;
        r.epoch = epoch + 1;
        r.epochs = config.epochs;
        r.iteration = it + 1;
        r.iterations_per_epoch = iterations;
        r.step = state.step;
        r.total_steps = total_steps;
        r.lr = lr;
        r.loss = v;
        r.running = Scaled(epoch_sum, 1.0 / std::max(1, epoch_count));
        r.seconds_per_iteration = loop_s / steps_this_run;
        r.elapsed_s = wall_at_start + SecondsSince(t_start);
        r.eta_s = r.seconds_per_iteration * static_cast<double>(total_steps - state.step);
        observer->OnIteration(r);
      }
      const bool out_of_time = config.max_minutes > 0 && SecondsSince(t_start) > 60.0 * config.max_minutes;
      if (it + 1 < iterations) {
        if (stop_requested()) return finish(false, true);
        if (out_of_time) return finish(false);
      }
      if (config.checkpoint_every_iters > 0 && (it + 1) % config.checkpoint_every_iters == 0 && it + 1 < iterations) {
        save();
      }
    }
    EpochRecord record;
    record.epoch = epoch + 1;
    record.step = state.step;
    record.lr = LearningRate(config, std::max<std::int64_t>(0, state.step - 1), total_steps);
    record.loss = Scaled(epoch_sum, 1.0 / std::max(1, epoch_count));
    const bool last = epoch + 1 == config.epochs;
    if (!monitor.empty() && ((epoch + 1) % config.monitor_every_epochs == 0 || last)) {
      const RectangleMetricAccumulator acc = MonitorAccuracy(model, monitor, device, observer);
      record.monitor_images = acc.images();
      record.monitor_accuracy = acc.AccuracyTable();
    }
    state.epoch = epoch + 1;
    state.iteration_in_epoch = 0;
    state.wall_s = wall_at_start + SecondsSince(t_start);
    record.wall_s = state.wall_s;
    state.history.push_back(record);
    if (observer) observer->OnEpoch(record, state.history);
    const bool out_of_time = config.max_minutes > 0 && SecondsSince(t_start) > 60.0 * config.max_minutes;
    if (!last && stop_requested()) return finish(false, true);
    if (out_of_time && !last) return finish(false);
    save();
  }
  return finish(true);
}

}  // namespace graspkit::nets
