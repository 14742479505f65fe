// The training loop (train.h).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <random>
#include <stdexcept>

#include <nlohmann/json.hpp>
#include <torch/torch.h>

#include "graspkit/core/error.h"
#include "graspkit/core/rectangle_metric.h"
#include "nets/checkpoint.h"
#include "nets/data_parallel.h"
#include "nets/image_tensor.h"
#include "nets/torchvision_resnet.h"
#include "graspkit/nets/distributed.h"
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

// --- several micro-batches a step: accumulation, and the ranks of a data-parallel run ---

// Seeds of micro-batch `micro` of a step: micro-batch 0 keeps the step's own (one process without
// accumulation trains as before), the others are drawn from it.
std::uint64_t MicroSeed(std::uint64_t step_seed, int micro) {
  return micro == 0 ? step_seed : Mix(step_seed, static_cast<std::uint64_t>(micro));
}

// Batch-norm running statistics with several micro-batches a step: each micro-batch's forward
// starts from the statistics as they were before the step, and the step ends with their mean over
// all micro-batches of all ranks. Ranks then agree, and K micro-batches in one process equal K
// ranks. (Normalisation during training uses each micro-batch's own statistics, as PyTorch's DDP
// without SyncBatchNorm does.)
class RunningStats {
 public:
  RunningStats(GraspRcnn& model, int micro_batches) : micro_batches_(micro_batches) {
    if (micro_batches <= 1) return;
    for (const auto& b : model->named_buffers()) {
      const std::string& k = b.key();
      auto ends = [&](const std::string& tail) {
        return k.size() >= tail.size() && k.compare(k.size() - tail.size(), tail.size(), tail) == 0;
      };
      if (ends("running_mean") || ends("running_var")) buffers_.push_back(b.value());
      if (ends("num_batches_tracked")) counters_.push_back(b.value());  // one forward a step, as one rank
    }
  }
  void Begin() {
    before_.clear();
    counters_before_.clear();
    sum_.clear();
    for (const torch::Tensor& b : buffers_) before_.push_back(b.clone());
    for (const torch::Tensor& c : counters_) counters_before_.push_back(c.clone());
  }
  void Restore(int a) {
    torch::NoGradGuard no_grad;
    if (a == 0) return;
    for (size_t i = 0; i < buffers_.size(); ++i) buffers_[i].copy_(before_[i]);
    for (size_t i = 0; i < counters_.size(); ++i) counters_[i].copy_(counters_before_[i]);
  }
  void Add() {
    for (size_t i = 0; i < buffers_.size(); ++i) {
      if (sum_.size() <= i) {
        sum_.push_back(buffers_[i].clone());
      } else {
        sum_[i] += buffers_[i];
      }
    }
  }
  void Finish(DataParallel* ranks) {
    if (buffers_.empty()) return;
    torch::NoGradGuard no_grad;
    if (ranks) ranks->AllReduceSum(sum_);
    for (size_t i = 0; i < buffers_.size(); ++i) buffers_[i].copy_(sum_[i] / micro_batches_);
  }

 private:
  int micro_batches_;
  std::vector<torch::Tensor> buffers_, before_, sum_, counters_, counters_before_;
};

constexpr int kLossFields = 7;
void ToArray(const LossValues& v, double* a) {
  const double f[kLossFields] = {v.total, v.rpn_objectness, v.rpn_box, v.head_class,
                                 v.head_box, v.segmentation, v.center};
  std::copy(f, f + kLossFields, a);
}
LossValues FromArray(const double* a) {
  LossValues v;
  v.total = a[0];
  v.rpn_objectness = a[1];
  v.rpn_box = a[2];
  v.head_class = a[3];
  v.head_box = a[4];
  v.segmentation = a[5];
  v.center = a[6];
  return v;
}

// The ranks' sums of a step's losses and non-finite micro-batches, and which parameters have a
// gradient on some rank (a stage-2 head sees no masks in one rank's micro-batch but in another's):
// those get zeros where they have none, so that every rank all-reduces the same tensors.
void AgreeOnStep(DataParallel& ranks, const std::vector<torch::Tensor>& params, LossValues& sum, int& non_finite) {
  const int n = static_cast<int>(params.size());
  torch::Tensor meta = torch::zeros({kLossFields + 1 + n}, torch::kFloat64);
  double* m = meta.data_ptr<double>();
  ToArray(sum, m);
  m[kLossFields] = non_finite;
  for (int i = 0; i < n; ++i) m[kLossFields + 1 + i] = params[i].grad().defined() ? 1 : 0;
  ranks.AllReduceSum({meta});
  sum = FromArray(m);
  non_finite = static_cast<int>(m[kLossFields]);
  for (int i = 0; i < n; ++i) {
    torch::Tensor p = params[i];
    if (m[kLossFields + 1 + i] > 0 && !p.grad().defined()) p.mutable_grad() = torch::zeros_like(p);
  }
}

// Any rank's stop request, and rank 0's clock, stop every rank at the same iteration.
void AgreeOnStop(DataParallel& ranks, bool& stop, bool& out_of_time) {
  torch::Tensor flags = torch::tensor({stop ? 1.0 : 0.0, ranks.rank() == 0 && out_of_time ? 1.0 : 0.0}, torch::kFloat64);
  ranks.AllReduceSum({flags});
  stop = flags[0].item<double>() > 0;
  out_of_time = flags[1].item<double>() > 0;
}

// The number of ranks for which `flag` holds.
int CountRanks(DataParallel& ranks, bool flag) {
  torch::Tensor t = torch::tensor({flag ? 1.0 : 0.0}, torch::kFloat64);
  ranks.AllReduceSum({t});
  return static_cast<int>(t.item<double>());
}

// Forwards the stop question only: ranks other than 0 report nothing.
class StopOnly : public TrainObserver {
 public:
  explicit StopOnly(TrainObserver* inner) : inner_(inner) {}
  bool ShouldStop() override { return inner_ && inner_->ShouldStop(); }

 private:
  TrainObserver* inner_;
};

std::unique_ptr<DataParallel> ConnectRanks(const ModelConfig& model, const TrainConfig& config,
                                           const std::vector<LabeledImage>& train,
                                           const std::vector<LabeledImage>& monitor, const TrainRun& run,
                                           const DistributedEnv& distributed, const torch::Device& device) {
  if (!distributed.distributed()) return nullptr;
  GRASPKIT_CHECK_ARG(device.is_cpu() || (device.is_cuda() && DataParallel::HasNccl()), "data-parallel training on ",
                     config.device,
                     " needs LibTorch's NCCL backend, which this build lacks (its Gloo backend is CPU only); "
                     "train with --device cpu");
  DataParallel::Agreement a;
  a.options_json = nlohmann::json{{"model", ToJson(model)},
                                  {"train", ToJson(config)},
                                  {"checkpoint", run.checkpoint.string()},
                                  {"resume", run.resume},
                                  {"monitor_images", monitor.size()}}
                       .dump();
  a.data_hash = TrainingDataHash(train) * 1000003ull ^ TrainingDataHash(monitor);
  a.data_images = static_cast<std::int64_t>(train.size());
  return DataParallel::Connect(distributed, a, device);
}

RectangleMetricAccumulator MonitorAccuracy(GraspRcnn& model, const std::vector<LabeledImage>& images,
                                           torch::Device device, TrainObserver* observer, DataParallel* dp) {
  RectangleMetricAccumulator acc;
  model->eval();
  if (dp) {
    // Rank r scores images r, r + W, ...; the scores are summed into one table (zeros elsewhere)
    // and every rank adds them in the images' order, as one process would.
    const int n = static_cast<int>(images.size());
    torch::Tensor scores = torch::zeros({n, 4}, torch::kFloat64);
    auto s = scores.accessor<double, 2>();
    for (int i = dp->rank(); i < n; i += dp->world_size()) {
      if (!images[i].grasps.empty()) {
        const std::vector<Grasp> ranked = DetectWithModel(model, images[i].bgr, device);
        const Top1Score t = ScoreTop1(&ranked, images[i].grasps);
        s[i][0] = 1;
        s[i][1] = t.scored;
        s[i][2] = t.predicted;
        s[i][3] = t.iou;
      }
      if (observer) observer->OnMonitorProgress(std::min(n, i + dp->world_size()), n);
    }
    dp->AllReduceSum({scores});
    for (int i = 0; i < n; ++i) {
      if (s[i][0] > 0) acc.Add(Top1Score{s[i][1] > 0, s[i][2] > 0, s[i][3]});
    }
    model->train();
    return acc;
  }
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
                          const TrainRun& run, TrainObserver* observer, const DistributedEnv& distributed) {
  model_config.Validate();
  config.Validate();
  GRASPKIT_CHECK_ARG(!train.empty(), "TrainDetector: the training set is empty");
  GRASPKIT_CHECK_ARG(!run.checkpoint.empty(), "TrainDetector: a checkpoint path is required");
  for (const LabeledImage& im : train) {
    GRASPKIT_CHECK_ARG(!im.bgr.empty() && im.bgr.type() == CV_8UC3, "TrainDetector: image ", im.name,
                       " is empty or not 8-bit BGR");
  }
  torch::Device device = ParseDevice(config.device);
  // Data-parallel on GPUs: "cuda" is each rank's own, cuda:LOCAL_RANK (torchrun's one GPU a process).
  if (distributed.distributed() && device.is_cuda() && !device.has_index()) {
    device = torch::Device(torch::kCUDA, static_cast<c10::DeviceIndex>(distributed.local_rank));
  }
  if (!run.resume) CheckInitWeights(model_config, config);
  const int world = distributed.distributed() ? distributed.world_size : 1;
  const int n = static_cast<int>(train.size());
  const int batch = std::min(config.batch_size, n);
  const int micro_batches = world * config.accumulate_steps;
  GRASPKIT_CHECK_ARG(batch % micro_batches == 0, "TrainDetector: a batch of ", batch, " images",
                     batch < config.batch_size ? " (the training set's size)" : "", " does not split into ",
                     micro_batches, " equal micro-batches (WORLD_SIZE ", world, " x accumulate_steps ",
                     config.accumulate_steps, ")");
  // Data-parallel: rendezvous, and the ranks' agreement on options and data (data_parallel.h).
  const std::unique_ptr<DataParallel> dp = ConnectRanks(model_config, config, train, monitor, run, distributed, device);
  DataParallel* const ranks = dp.get();
  const int rank = ranks ? ranks->rank() : 0;
  StopOnly stop_only(observer);
  if (rank != 0) observer = &stop_only;  // rank 0 alone reports, logs and writes
  at::set_num_threads(config.threads);
  const auto t_start = Clock::now();

  torch::manual_seed(Mix(config.seed, 0));  // initial weights
  GraspRcnn model(model_config);
  TrainState state;
  state.config = config;
  std::error_code ec;
  const bool resuming = run.resume && std::filesystem::exists(run.checkpoint, ec);
  if (ranks) {
    const int seeing = CountRanks(*ranks, resuming);
    if (seeing != 0 && seeing != world) {
      throw std::runtime_error("rank " + std::to_string(rank) + ": the checkpoint " + run.checkpoint.string() +
                               " to resume from exists on " + std::to_string(seeing) + " of " +
                               std::to_string(world) + " ranks; every rank must see it (a shared folder)");
    }
  }
  if (resuming) {
    LoadWeightsInto(model, run.checkpoint);
    LoadedCheckpoint stored = LoadCheckpoint(run.checkpoint);
    GRASPKIT_CHECK_DATA(stored.state.has_value(), "checkpoint ", run.checkpoint.string(),
                        ": has no training state to resume from");
    state = *stored.state;
    if (ranks) {
      torch::Tensor step0 = torch::tensor({static_cast<double>(state.step)}, torch::kFloat64);
      ranks->Broadcast({step0});
      const int others = CountRanks(*ranks, step0.item<double>() != static_cast<double>(state.step));
      if (others > 0) {
        throw std::runtime_error("rank " + std::to_string(rank) + ": " + std::to_string(others) +
                                 " rank(s) found another checkpoint at " + run.checkpoint.string() +
                                 " than rank 0 (step " + std::to_string(static_cast<std::int64_t>(step0.item<double>())) +
                                 "); every rank must see the same file");
      }
    }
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
  if (ranks) {
    // Every rank starts from rank 0's weights (the same seed gives them anyway; this makes it so).
    std::vector<torch::Tensor> all = model->parameters();
    for (const torch::Tensor& b : model->buffers()) all.push_back(b);
    ranks->Broadcast(all);
  }
  model->to(device);
  model->train();
  torch::optim::SGD optimizer(model->parameters(), torch::optim::SGDOptions(config.lr)
                                                       .momentum(config.momentum)
                                                       .weight_decay(config.weight_decay));
  if (resuming) LoadOptimizerState(optimizer, run.checkpoint, device);

  const int iterations = std::max(1, n / batch);  // the last partial batch is dropped
  const std::int64_t total_steps = static_cast<std::int64_t>(iterations) * config.epochs;
  const cv::Size canvas(model_config.input_width, model_config.input_height);
  const cv::Scalar fill = FillColour(model_config);
  const bool stage2 = model_config.segmentation_channels > 0 || model_config.center_channels > 0;
  const PixelNormalization norm = PixelNormalizationOf(model_config);

  const double wall_at_start = state.wall_s;
  auto save = [&] {
    state.wall_s = wall_at_start + SecondsSince(t_start);
    if (rank == 0) SaveCheckpoint(run.checkpoint, model, &state, &optimizer);
    if (observer) observer->OnCheckpoint(run.checkpoint, state.step);
  };
  auto finish = [&](bool finished, bool interrupted = false) {
    state.finished = finished;
    save();
    if (ranks) ranks->Barrier();  // no rank returns before rank 0's checkpoint is on disk
    return ResultOf(state, finished, interrupted);
  };
  auto stop_requested = [&] { return observer && observer->ShouldStop(); };

  const auto t_loop = Clock::now();
  std::int64_t steps_this_run = 0;
  int bad_steps = 0;
  const std::vector<torch::Tensor> params = model->parameters();
  RunningStats running_stats(model, micro_batches);
  for (int epoch = state.epoch; epoch < config.epochs; ++epoch) {
    const std::vector<int> order = EpochOrder(n, config.seed, epoch);
    LossValues epoch_sum;
    int epoch_count = 0;
    // Losses of the iterations done before a resume are not in the checkpoint: the epoch mean
    // then covers this invocation's iterations only.
    for (int it = state.iteration_in_epoch; it < iterations; ++it) {
      const std::int64_t step = static_cast<std::int64_t>(epoch) * iterations + it;
      const double lr = LearningRate(config, step, total_steps);
      SetLearningRate(optimizer, lr);
      optimizer.zero_grad();
      // This rank's micro-batches of the step (MicroBatchOf): one process without accumulation
      // runs micro-batch 0, the whole batch, as it always has.
      LossValues v;
      int non_finite = 0;
      running_stats.Begin();
      for (int a = 0; a < config.accumulate_steps; ++a) {
        const int micro = rank * config.accumulate_steps + a;
        const MicroBatchSlice slice = MicroBatchOf(batch, micro_batches, micro);
        std::mt19937_64 rng(MicroSeed(Mix(config.seed, 2 * static_cast<std::uint64_t>(step) + 7), micro));
        torch::manual_seed(MicroSeed(Mix(config.seed, 2 * static_cast<std::uint64_t>(step) + 8), micro));
        std::vector<torch::Tensor> images;
        std::vector<GraspTargets> targets;
        std::vector<ObjectTargets> objects;
        bool any_mask = false;
        for (int b = slice.begin; b < slice.end; ++b) {
          const LabeledImage& im = train[order[(static_cast<size_t>(it) * batch + b) % n]];
          const CanvasSample s = AugmentToCanvas(im.bgr, im.grasps, canvas, config.augment, fill, rng);
          images.push_back(BgrImageToTensor(s.bgr, norm));
          targets.push_back(GraspsToTargets(s.grasps, model_config.angle_bins, device));
          objects.push_back(stage2 ? ObjectTargetsOf(im, s, canvas) : ObjectTargets{});
          any_mask = any_mask || objects.back().has_mask;
        }
        running_stats.Restore(a);
        const GraspLosses losses =
            model->Losses(torch::stack(images).to(device), targets, any_mask ? &objects : nullptr);
        const torch::Tensor total = losses.Total(config.segmentation_weight, config.center_weight);
        const LossValues mv = Values(losses, config);
        if (!std::isfinite(mv.total)) {
          ++non_finite;
        } else {
          // The micro-batches' mean gradient: summed here and over the ranks by all-reduce.
          (micro_batches > 1 ? total * (1.0 / micro_batches) : total).backward();
        }
        running_stats.Add();
        Accumulate(v, mv);
      }
      if (ranks) AgreeOnStep(*ranks, params, v, non_finite);
      if (micro_batches > 1) v = Scaled(v, 1.0 / micro_batches);
      running_stats.Finish(ranks);
      if (non_finite > 0) {
        if (++bad_steps > 5) {
          throw std::runtime_error("training diverged: the loss was not finite for 6 iterations in a row (step " +
                                   std::to_string(step + 1) + ", lr " + std::to_string(lr) +
                                   "); lower --lr or raise --warmup-iters");
        }
      } else {
        bad_steps = 0;
        if (ranks) {
          std::vector<torch::Tensor> grads;
          for (const torch::Tensor& p : params) {
            if (p.grad().defined()) grads.push_back(p.grad());
          }
          ranks->AllReduceSum(grads);
        }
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
      bool out_of_time = config.max_minutes > 0 && SecondsSince(t_start) > 60.0 * config.max_minutes;
      if (it + 1 < iterations) {
        bool stop = stop_requested();
        if (ranks) AgreeOnStop(*ranks, stop, out_of_time);
        if (stop) return finish(false, true);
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
      const RectangleMetricAccumulator acc = MonitorAccuracy(model, monitor, device, observer, ranks);
      record.monitor_images = acc.images();
      record.monitor_accuracy = acc.AccuracyTable();
    }
    state.epoch = epoch + 1;
    state.iteration_in_epoch = 0;
    state.wall_s = wall_at_start + SecondsSince(t_start);
    record.wall_s = state.wall_s;
    state.history.push_back(record);
    if (observer) observer->OnEpoch(record, state.history);
    bool out_of_time = config.max_minutes > 0 && SecondsSince(t_start) > 60.0 * config.max_minutes;
    if (!last) {
      bool stop = stop_requested();
      if (ranks) AgreeOnStop(*ranks, stop, out_of_time);
      if (stop) return finish(false, true);
      if (out_of_time) return finish(false);
    }
    save();
  }
  return finish(true);
}

}  // namespace graspkit::nets
