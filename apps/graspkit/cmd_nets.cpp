// graspkit train / eval / detect and bench detect: the Faster R-CNN grasp detector (graspkit::nets).
// This file includes no LibTorch header: it talks to the library through grasp_detector.h,
// train.h and evaluate.h, so it compiles as fast as the other commands.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <tuple>

#include <opencv2/imgproc.hpp>

#include "commands.h"
#include "graspkit/config/json_config.h"
#include "graspkit/core/error.h"
#include "graspkit/core/rectangle_metric.h"
#include "graspkit/data/cornell.h"
#include "graspkit/data/splits.h"
#include "graspkit/vision/draw.h"

#ifdef GRASPKIT_HAS_NETS
#include "graspkit/nets/evaluate.h"
#include "graspkit/nets/grasp_detector.h"
#include "graspkit/nets/labeled_image.h"
#include "graspkit/nets/model_config.h"
#include "graspkit/nets/train.h"
#endif

namespace graspkit::cli {

#ifdef GRASPKIT_HAS_NETS
namespace {

using nets::LabeledImage;
using nets::ModelConfig;
using nets::TrainConfig;

}  // namespace

// ------------------------------------------------------------------ model file resolution

// --model, else $GRASPKIT_MODEL, else <exe>/../share/graspkit/models/default.pt (installed), else
// <source tree>/models/default.pt (build tree).
std::filesystem::path ResolveModel(const std::string& flag) {
  std::error_code ec;
  if (!flag.empty()) return flag;
  if (const char* env = std::getenv("GRASPKIT_MODEL"); env && *env) {
    GRASPKIT_CHECK_DATA(std::filesystem::is_regular_file(env, ec), "GRASPKIT_MODEL=", env, ": no such file");
    return env;
  }
  std::vector<std::filesystem::path> candidates;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) candidates.push_back(exe.parent_path().parent_path() / "share" / "graspkit" / "models" / "default.pt");
#ifdef GRASPKIT_SOURCE_DIR
  candidates.push_back(std::filesystem::path(GRASPKIT_SOURCE_DIR) / "models" / "default.pt");
#endif
  std::string tried;
  for (const auto& c : candidates) {
    if (std::filesystem::is_regular_file(c, ec)) return c;
    tried += " " + c.string();
  }
  throw DataError("no model given and no default model found (tried $GRASPKIT_MODEL and" + tried +
                  "); pass --model or train one with `graspkit train`");
}

DetectedGrasps DetectOnce(const cv::Mat& bgr, const std::string& model, int threads) {
  DetectedGrasps d;
  d.model = ResolveModel(model);
  nets::DetectorOptions options;
  options.threads = threads;
  auto detector = nets::CreateGraspDetector(d.model, options);
  d.describe = detector->Describe();
  nets::DetectionTiming timing;
  d.grasps = detector->DetectTimed(bgr, &timing);
  d.total_ms = timing.total_ms;
  return d;
}

namespace {

// ------------------------------------------------------------------ data

std::vector<LabeledImage> LoadImages(const std::vector<std::string>& dirs, bool quiet) {
  std::vector<LabeledImage> out;
  for (const std::string& dir : dirs) {
    const std::vector<CornellSample> samples = ScanCornell(dir);
    std::string group = std::filesystem::path(dir).lexically_normal().filename().string();
    if (group.empty()) group = std::filesystem::path(dir).lexically_normal().parent_path().filename().string();
    for (const CornellSample& s : samples) {
      LabeledImage im;
      im.name = s.name;
      im.id = s.id;
      im.group = group;
      im.bgr = ReadRgb(s);
      im.grasps = LoadLabels(s).positive;
      out.push_back(std::move(im));
    }
    if (!quiet) std::fprintf(stderr, "loaded %zu images from %s\n", samples.size(), dir.c_str());
  }
  return out;
}

std::vector<int> Ids(const std::vector<LabeledImage>& images) {
  std::vector<int> ids;
  for (const LabeledImage& im : images) ids.push_back(im.id);
  return ids;
}

std::vector<std::string> Sources(const std::vector<LabeledImage>& images) {
  std::vector<std::string> sources;
  for (const LabeledImage& im : images) sources.push_back(im.group);
  return sources;
}

std::vector<LabeledImage> Subset(const std::vector<LabeledImage>& images, const std::vector<int>& idx) {
  std::vector<LabeledImage> out;
  for (int i : idx) out.push_back(images[i]);
  return out;
}

// ------------------------------------------------------------------ shared flags

std::pair<int, int> ParseSize(const std::string& text) {
  int w = 0, h = 0;
  char x = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || (x != 'x' && x != 'X')) {
    throw UsageError("--input expects WIDTHxHEIGHT in pixels (e.g. 320x240), got \"" + text + "\"");
  }
  return {w, h};
}

// Architecture flags: a preset, optionally a JSON file, then individual overrides.
struct ModelFlags {
  std::string preset = "cpu", config_file, pyramid, input;
  int backbone = 0, channels = 0, head_hidden = 0;
  double width = 0;

  void Add(CLI::App* cmd) {
    cmd->add_option("--preset", preset, "Architecture preset: cpu (chosen by measurement, docs/detector.md) or paper "
                                        "(ResNet-101 + AFPN, 256 channels, 640x480)")
        ->check(CLI::IsMember({"cpu", "paper"}));
    cmd->add_option("--model-config", config_file, "Model configuration JSON (strict; replaces the preset)");
    cmd->add_option("--backbone", backbone, "ResNet depth")->check(CLI::IsMember({18, 34, 50, 101}));
    cmd->add_option("--width", width, "Backbone channel multiplier (1 = the paper's)");
    cmd->add_option("--pyramid", pyramid, "fpn | afpn")->check(CLI::IsMember({"fpn", "afpn"}));
    cmd->add_option("--channels", channels, "Pyramid channels");
    cmd->add_option("--head-hidden", head_hidden, "Grasp head width");
    cmd->add_option("--input", input, "Network canvas WIDTHxHEIGHT (images are letterboxed into it)");
  }

  ModelConfig Build() const {
    ModelConfig c = nets::ModelPreset(preset);
    if (!config_file.empty()) c = nets::ModelConfigFromJson(ReadJsonFile(config_file), config_file);
    if (backbone) c.backbone_depth = backbone;
    if (width > 0) c.backbone_width = width;
    if (!pyramid.empty()) c.pyramid = nets::ParsePyramidKind(pyramid);
    if (channels) {
      c.pyramid_channels = channels;
      c.attention_channels = std::max(1, channels / 2);
    }
    if (head_hidden) c.head_hidden = head_hidden;
    if (!input.empty()) std::tie(c.input_width, c.input_height) = ParseSize(input);
    c.Validate();
    return c;
  }
};

struct TrainFlags {
  TrainConfig t;
  std::string schedule = "cosine";
  bool no_augment = false;

  void Add(CLI::App* cmd) {
    cmd->add_option("--epochs", t.epochs, "Epochs")->check(Positive());
    cmd->add_option("--batch", t.batch_size, "Images per iteration (the paper: 12)")->check(Positive());
    cmd->add_option("--lr", t.lr, "Peak learning rate (SGD; the paper: 0.01)");
    cmd->add_option("--momentum", t.momentum, "SGD momentum");
    cmd->add_option("--weight-decay", t.weight_decay, "Weight decay");
    cmd->add_option("--warmup-iters", t.warmup_iters, "Linear warm-up iterations");
    cmd->add_option("--schedule", schedule, "cosine | step | constant")->check(CLI::IsMember({"cosine", "step", "constant"}));
    cmd->add_option("--seed", t.seed, "Seed (initial weights, order, augmentation)");
    cmd->add_option("--threads", t.threads, "Intra-op threads")->check(Positive());
    cmd->add_option("--device", t.device, "cpu | cuda | cuda:N");
    cmd->add_option("--checkpoint-every", t.checkpoint_every_iters, "Also checkpoint every N iterations (0: per epoch only)");
    cmd->add_option("--monitor-every", t.monitor_every_epochs, "Measure accuracy every N epochs");
    cmd->add_option("--max-minutes", t.max_minutes, "Stop with a checkpoint after this many minutes (resume later)");
    cmd->add_flag("--no-augment", no_augment, "Train without augmentation");
  }

  TrainConfig Build() const {
    TrainConfig c = t;
    c.schedule = nets::ParseLrSchedule(schedule);
    c.augment.enabled = !no_augment;
    c.Validate();
    return c;
  }
};

// ------------------------------------------------------------------ progress, CSV, plot

std::string Clock(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "--:--";
  const long s = std::lround(seconds);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
  return buf;
}

std::string AccuracyColumns(const nets::EpochRecord& r) {
  std::string out;
  for (double j : kReportedJaccardThresholds) {
    const auto it = r.monitor_accuracy.find(JaccardThresholdLabel(j));
    char buf[32];
    std::snprintf(buf, sizeof buf, ",%s", it == r.monitor_accuracy.end() ? "" : std::to_string(it->second).c_str());
    out += buf;
  }
  return out;
}

void WriteCsv(const std::filesystem::path& path, const std::vector<nets::EpochRecord>& history,
              const std::string& monitor) {
  std::ostringstream os;
  os << "epoch,step,lr,loss,rpn_objectness,rpn_box,head_class,head_box,wall_s,monitor_set,monitor_images,"
        "acc_0.25,acc_0.30,acc_0.35,acc_0.40\n";
  for (const nets::EpochRecord& r : history) {
    os << r.epoch << "," << r.step << "," << r.lr << "," << r.loss.total << "," << r.loss.rpn_objectness << ","
       << r.loss.rpn_box << "," << r.loss.head_class << "," << r.loss.head_box << "," << r.wall_s << ","
       << monitor << "," << r.monitor_images << AccuracyColumns(r) << "\n";
  }
  WriteTextFileAtomic(path, os.str());
}

// Two panels: the epoch-mean losses (log scale) and the monitor accuracy at J = 0.25.
void WritePlot(const std::filesystem::path& path, const std::vector<nets::EpochRecord>& history,
               const std::string& monitor) {
  const int W = 900, H = 380, pad = 50;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  const int pw = (W - 3 * pad) / 2, ph = H - 2 * pad;
  const int n = static_cast<int>(history.size());
  auto panel = [&](int x0, const std::string& title) {
    cv::rectangle(img, {x0, pad}, {x0 + pw, pad + ph}, cv::Scalar(0, 0, 0), 1);
    cv::putText(img, title, {x0, pad - 12}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    cv::putText(img, "epoch 1", {x0, pad + ph + 18}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    cv::putText(img, std::to_string(std::max(1, n)), {x0 + pw - 20, pad + ph + 18}, cv::FONT_HERSHEY_SIMPLEX, 0.4,
                cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  };
  auto xpos = [&](int x0, int i) { return x0 + (n <= 1 ? pw / 2 : i * pw / (n - 1)); };
  panel(pad, "loss (log): total, head class (red), RPN (blue)");
  panel(2 * pad + pw, "top-1 accuracy, J > 0.25, " + monitor + " images");
  double lo = 1e9, hi = -1e9;
  for (const auto& r : history) {
    for (double v : {r.loss.total, r.loss.head_class, r.loss.rpn_objectness + r.loss.rpn_box}) {
      if (v > 0 && std::isfinite(v)) {
        lo = std::min(lo, std::log10(v));
        hi = std::max(hi, std::log10(v));
      }
    }
  }
  if (hi <= lo) hi = lo + 1;
  auto curve = [&](auto value, const cv::Scalar& colour, int x0, double vlo, double vhi, bool log) {
    std::vector<cv::Point> pts;
    for (int i = 0; i < n; ++i) {
      double v = value(history[i]);
      if (v < 0 || !std::isfinite(v)) continue;
      if (log) v = std::log10(std::max(v, 1e-9));
      const double f = (v - vlo) / (vhi - vlo);
      pts.emplace_back(xpos(x0, i), pad + ph - static_cast<int>(std::lround(std::clamp(f, 0.0, 1.0) * ph)));
    }
    if (pts.size() == 1) cv::circle(img, pts[0], 3, colour, -1);
    if (pts.size() > 1) cv::polylines(img, pts, false, colour, 2, cv::LINE_AA);
  };
  curve([](const nets::EpochRecord& r) { return r.loss.total; }, cv::Scalar(0, 0, 0), pad, lo, hi, true);
  curve([](const nets::EpochRecord& r) { return r.loss.head_class; }, cv::Scalar(0, 0, 220), pad, lo, hi, true);
  curve([](const nets::EpochRecord& r) { return r.loss.rpn_objectness + r.loss.rpn_box; }, cv::Scalar(220, 0, 0), pad,
        lo, hi, true);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", std::pow(10.0, hi));
  cv::putText(img, buf, {4, pad + 10}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  std::snprintf(buf, sizeof buf, "%.3g", std::pow(10.0, lo));
  cv::putText(img, buf, {4, pad + ph}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  const int x1 = 2 * pad + pw;
  cv::putText(img, "1.0", {x1 - 28, pad + 10}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::putText(img, "0.0", {x1 - 28, pad + ph}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  curve(
      [](const nets::EpochRecord& r) {
        const auto it = r.monitor_accuracy.find("0.25");
        return it == r.monitor_accuracy.end() ? -1.0 : it->second;
      },
      cv::Scalar(0, 140, 0), x1, 0.0, 1.0, false);
  WriteImageAtomic(path, img);
}

// Progress on stderr: a redrawn bar on a terminal, one line every `every` iterations otherwise.
class Progress : public nets::TrainObserver {
 public:
  Progress(std::string csv, std::string plot, std::string monitor, bool quiet)
      : csv_(std::move(csv)), plot_(std::move(plot)), monitor_(std::move(monitor)), quiet_(quiet),
        tty_(isatty(fileno(stderr)) != 0) {}

  void OnIteration(const nets::IterationReport& r) override {
    if (quiet_) return;
    const int every = 10;
    if (!tty_ && r.iteration % every != 0 && r.iteration != r.iterations_per_epoch) return;
    const int width = 24;
    const int filled = r.iterations_per_epoch ? width * r.iteration / r.iterations_per_epoch : 0;
    std::string bar(filled, '#');
    bar += std::string(width - filled, '.');
    std::fprintf(stderr,
                 "%sepoch %d/%d [%s] %d/%d  loss %.3f (rpn %.3f+%.3f, head %.3f+%.3f)  lr %.4g  %.2f s/it  %s  ETA %s%s",
                 tty_ ? "\r" : "", r.epoch, r.epochs, bar.c_str(), r.iteration, r.iterations_per_epoch, r.running.total,
                 r.running.rpn_objectness, r.running.rpn_box, r.running.head_class, r.running.head_box, r.lr,
                 r.seconds_per_iteration, Clock(r.elapsed_s).c_str(), Clock(r.eta_s).c_str(), tty_ ? "" : "\n");
    std::fflush(stderr);
  }

  void OnMonitorProgress(int done, int total) override {
    if (quiet_ || !tty_) return;
    std::fprintf(stderr, "\r  measuring accuracy on %s images %d/%d%20s", monitor_.c_str(), done, total, "");
    std::fflush(stderr);
  }

  void OnEpoch(const nets::EpochRecord& r, const std::vector<nets::EpochRecord>& history) override {
    if (!quiet_) {
      std::fprintf(stderr, "%sepoch %d done: loss %.4f, lr %.4g, wall %s", tty_ ? "\r" : "", r.epoch, r.loss.total, r.lr,
                   Clock(r.wall_s).c_str());
      if (r.monitor_images > 0) {
        std::fprintf(stderr, ", %s accuracy (J>0.25) %.4f on %d images", monitor_.c_str(),
                     r.monitor_accuracy.at("0.25"), r.monitor_images);
      }
      std::fprintf(stderr, "%30s\n", "");
    }
    if (!csv_.empty()) WriteCsv(csv_, history, monitor_);
    if (!plot_.empty()) WritePlot(plot_, history, monitor_);
  }

 private:
  std::string csv_, plot_, monitor_;
  bool quiet_, tty_;
};

// ------------------------------------------------------------------ JSON helpers

nlohmann::json AccuracyJson(const RectangleMetricAccumulator& acc) { return acc.AccuracyTable(); }

nlohmann::json EvaluationJson(const nets::EvaluationResult& r) {
  nlohmann::json per = nlohmann::json::object();
  for (const auto& [group, acc] : r.per_group) per[group] = {{"images", acc.images()}, {"accuracy", AccuracyJson(acc)}};
  return per;
}

// Each scored image, for paired comparisons (graspkit compare) and failure lists.
std::vector<ScoredImage> Scores(const nets::EvaluationResult& r) {
  std::vector<ScoredImage> out;
  for (const nets::ImageScore& s : r.per_image) out.push_back({s.group, s.name, s.id, s.iou});
  return out;
}

void PrintAccuracyTable(const std::map<std::string, double>& acc) {
  std::printf("%-10s %s\n", "Jaccard >", "top-1 accuracy (|dtheta| < 30 deg)");
  for (const auto& [j, a] : acc) std::printf("%-10s %.4f\n", j.c_str(), a);
}

nets::DetectorOptions Options(const std::string& device, int threads) {
  nets::DetectorOptions o;
  o.device = device;
  o.threads = threads;
  return o;
}

// ------------------------------------------------------------------ train

void RegisterTrain(CLI::App& app) {
  auto* cmd = app.add_subcommand("train", "Train the Faster R-CNN grasp detector (SGD; resumable checkpoints)");
  struct Opts {
    std::vector<std::string> data;
    std::string out = "graspkit-model.pt", log, plot, split = "image", export_path;
    double val_fraction = 0;
    int monitor_images = 64;
    bool resume = false, json = false, quiet = false, print_config = false;
    ModelFlags model;
    TrainFlags train;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--data", o->data, "Cornell folders (full layout or flat crop folders); all are used");
  cmd->add_flag("--print-config", o->print_config,
                "Print the resolved model and train configurations as JSON and exit (edit and pass back with "
                "--model-config)");
  cmd->add_option("-o,--out", o->out, "Checkpoint to write (also the resume point)");
  cmd->add_flag("--resume", o->resume, "Continue from --out when it exists (same architecture required)");
  cmd->add_option("--export", o->export_path,
                  "When the run has finished, also write the model alone (float16 weights, no optimiser state) here");
  cmd->add_option("--val-fraction", o->val_fraction, "Hold out this fraction of image ids for validation (0: none)")
      ->check(CLI::Range(0.0, 0.5));
  cmd->add_option("--split", o->split, "How ids are held out: image (seeded) or object (contiguous ids)")
      ->check(CLI::IsMember({"image", "object"}));
  cmd->add_option("--monitor-images", o->monitor_images,
                  "Without validation: training images whose accuracy is logged (labelled 'train')");
  cmd->add_option("--log", o->log, "CSV log, one row per epoch");
  cmd->add_option("--plot", o->plot, "PNG plot of loss and accuracy");
  cmd->add_flag("--json", o->json, "Print the result as JSON");
  cmd->add_flag("-q,--quiet", o->quiet, "No progress on stderr");
  o->model.Add(cmd);
  o->train.Add(cmd);
  cmd->callback([o] {
    const ModelConfig model = o->model.Build();
    const TrainConfig train = o->train.Build();
    if (o->print_config) {
      PrintJson({{"model", nets::ToJson(model)}, {"train", nets::ToJson(train)}});
      return;
    }
    if (o->data.empty()) throw UsageError("train: --data is required");
    const std::vector<LabeledImage> images = LoadImages(o->data, o->quiet);
    std::vector<LabeledImage> train_set, monitor;
    std::string monitor_name = "val";
    if (o->val_fraction > 0) {
      const int k = std::max(2, static_cast<int>(std::lround(1.0 / o->val_fraction)));
      const Fold fold = MakeFolds(Ids(images), k, ParseSplitKind(o->split), train.seed, Sources(images)).front();
      train_set = Subset(images, fold.train);
      monitor = Subset(images, fold.test);
    } else {
      train_set = images;
      monitor_name = "train";
      // A fixed, evenly spread subset of the training images: a training-set score, named so.
      const int m = std::min<int>(o->monitor_images, static_cast<int>(images.size()));
      for (int i = 0; i < m; ++i) monitor.push_back(images[static_cast<size_t>(i) * images.size() / m]);
    }
    if (!o->quiet) {
      std::fprintf(stderr, "training on %zu images, monitoring %zu %s images; %lld parameters; checkpoint %s\n",
                   train_set.size(), monitor.size(), monitor_name.c_str(),
                   static_cast<long long>(nets::ParameterCount(model)), o->out.c_str());
    }
    Progress progress(o->log, o->plot, monitor_name, o->quiet);
    const nets::TrainResult r = nets::TrainDetector(model, train, train_set, monitor, {o->out, o->resume}, &progress);
    if (!o->export_path.empty() && r.finished) nets::ExportModel(o->out, o->export_path, true);
    nlohmann::json last = nlohmann::json::object();
    if (!r.history.empty()) {
      const nets::EpochRecord& e = r.history.back();
      last = {{"epoch", e.epoch}, {"loss", e.loss.total}, {"monitor_images", e.monitor_images},
              {"monitor_accuracy", e.monitor_accuracy}};
    }
    if (o->json) {
      PrintJson({{"checkpoint", o->out},
                 {"exported", !o->export_path.empty() && r.finished ? nlohmann::json(o->export_path) : nlohmann::json(nullptr)},
                 {"finished", r.finished},
                 {"epochs_completed", r.epochs_completed},
                 {"steps", r.steps},
                 {"wall_s", r.wall_s},
                 {"train_images", train_set.size()},
                 {"monitor_set", monitor_name},
                 {"last_epoch", last}});
    } else {
      std::printf("%s after %d epoch(s), %lld iterations, %s wall time; checkpoint %s\n",
                  r.finished ? "finished" : "stopped (time limit; run again with --resume)", r.epochs_completed,
                  static_cast<long long>(r.steps), Clock(r.wall_s).c_str(), o->out.c_str());
      if (!o->export_path.empty() && r.finished) std::printf("model exported to %s\n", o->export_path.c_str());
    }
  });
}

// ------------------------------------------------------------------ eval

// A finished fold's JSON, checked for what the summary reads from it.
nlohmann::json ReadFoldResult(const std::filesystem::path& file) {
  const nlohmann::json r = ReadJsonFile(file);
  bool ok = r.is_object() && r.contains("images") && r.at("images").is_number_integer() && r.contains("accuracy") &&
            r.at("accuracy").is_object();
  for (const char* key : {"model_ms_per_image", "ms_per_image", "train_wall_s"}) {
    ok = ok && r.contains(key) && r.at(key).is_number();
  }
  if (ok) {
    for (const auto& [j, a] : r.at("accuracy").items()) ok = ok && a.is_number();
  }
  GRASPKIT_CHECK_DATA(ok, file.string(),
                      ": not a fold result (expected images, accuracy, model_ms_per_image, ms_per_image, "
                      "train_wall_s)");
  return r;
}

DataError NoPerImageScores(const std::filesystem::path& fold_file) {
  return DataError(fold_file.string() +
                   " has no per-image scores (written before they were kept): add --rescore to score its checkpoint "
                   "again");
}

// What the results of a fold run depend on: the data (images per folder name: the paths differ
// between machines), the architecture, the training (less what only changes speed or
// bookkeeping), the split and each fold's test ids. A work folder records it in protocol.json, and
// a rerun with another protocol is refused instead of mixing stale fold results in.
nlohmann::json FoldProtocol(const std::vector<LabeledImage>& images, const ModelConfig& model,
                            const TrainConfig& train, const std::string& split, const std::vector<Fold>& folds) {
  std::map<std::string, int> per_group;
  for (const LabeledImage& im : images) ++per_group[im.group];
  nlohmann::json t = nets::ToJson(train);
  for (const char* key : {"max_minutes", "threads", "device", "checkpoint_every_iters", "monitor_every_epochs"}) {
    t.erase(key);
  }
  nlohmann::json test_ids = nlohmann::json::array();
  for (const Fold& f : folds) test_ids.push_back(f.test);
  return {{"data", per_group},        {"model", nets::ToJson(model)}, {"train", t},
          {"split", split},           {"folds", folds.size()},        {"test_ids", test_ids}};
}

void CheckFoldProtocol(const std::filesystem::path& work, const nlohmann::json& protocol) {
  const std::filesystem::path file = work / "protocol.json";
  std::error_code ec;
  const bool present = std::filesystem::exists(file, ec);
  if (ec) throw DataError("cannot read " + file.string() + ": " + ec.message());
  if (!present) {
    // Fold results without a protocol cannot be checked: refuse them rather than adopt them.
    for (const auto& entry : std::filesystem::directory_iterator(work, ec)) {
      const std::string name = entry.path().filename().string();
      if (name.rfind("fold", 0) == 0) {
        throw DataError("work folder " + work.string() + " holds " + name +
                        " but no protocol.json: its folds cannot be checked against this command; use another "
                        "--work");
      }
    }
    WriteTextFileAtomic(file, protocol.dump(2) + "\n");
    return;
  }
  const nlohmann::json stored = ReadJsonFile(file);
  if (stored == protocol) return;
  const JsonDifference d = JsonDifferences(stored, protocol).front();
  throw DataError("work folder " + work.string() + " holds folds of another protocol (" + d.key + ": " + d.AText() +
                  " there, " + d.BText() + " now); use another --work or the same options");
}

void RegisterEval(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "eval", "Top-1 rectangle-metric accuracy (J > 0.25/0.30/0.35/0.40) and time per image; with --folds, k-fold "
              "cross-validation (trains each fold)");
  struct Opts {
    std::vector<std::string> data;
    std::string model_path, split = "image", work, device = "cpu", per_image;
    int folds = 0, threads = 2;
    bool json = false, quiet = false, rescore = false;
    ModelFlags model;
    TrainFlags train;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--data", o->data, "Cornell folders (full frames and flat crop folders)")->required();
  cmd->add_option("--model", o->model_path, "Checkpoint (default: $GRASPKIT_MODEL or the shipped models/default.pt)");
  cmd->add_option("--folds", o->folds, "k-fold cross-validation: train on k-1 folds, test on the held-out one")
      ->check(CLI::Range(2, 20));
  cmd->add_option("--split", o->split, "Folds by image (seeded ids) or object (contiguous id blocks within each data folder)")
      ->check(CLI::IsMember({"image", "object"}));
  cmd->add_option("--work", o->work, "Folder for fold checkpoints and results (default folds-SPLIT-K); rerun to resume");
  cmd->add_option("--eval-threads", o->threads, "Threads for evaluation")->check(Positive());
  cmd->add_option("--eval-device", o->device, "Device for evaluation");
  cmd->add_option("--per-image", o->per_image,
                  "Also write each image's score here (CSV: fold, folder, name, id, IoU, correct at each J)");
  auto* rescore = cmd->add_flag("--rescore", o->rescore,
                                "With --folds: score the finished folds' checkpoints again and add their per-image "
                                "results to foldK.json (the accuracy must come out the same); trains no fold");
  cmd->add_flag("--json", o->json, "Print JSON");
  cmd->add_flag("-q,--quiet", o->quiet, "No progress on stderr");
  o->model.Add(cmd);
  o->train.Add(cmd);
  cmd->callback([o, rescore] {
    if (o->rescore && o->folds == 0) throw UsageError(rescore->get_name() + " needs --folds");
    const std::vector<LabeledImage> images = LoadImages(o->data, o->quiet);
    nlohmann::json out;
    std::vector<std::pair<int, std::vector<ScoredImage>>> per_image;  // (fold or -1, its images)
    if (o->folds == 0) {
      const std::filesystem::path path = ResolveModel(o->model_path);
      auto detector = nets::CreateGraspDetector(path, Options(o->device, o->threads));
      if (!o->quiet) std::fprintf(stderr, "%s\n", detector->Describe().c_str());
      const nets::EvaluationResult r = nets::Evaluate(*detector, images, [&](int done, int total) {
        if (!o->quiet && isatty(fileno(stderr))) std::fprintf(stderr, "\r  %d/%d", done, total);
      });
      if (!o->quiet && isatty(fileno(stderr))) std::fprintf(stderr, "\n");
      out = {{"images", r.overall.images()},
             {"split", "none"},
             {"folds", 0},
             {"accuracy", AccuracyJson(r.overall)},
             {"model_ms_per_image", r.model_ms_per_image},
             {"ms_per_image", r.ms_per_image},
             {"model", path.string()},
             {"per_folder", EvaluationJson(r)},
             {"skipped_no_ground_truth", r.skipped_no_ground_truth}};
      per_image.emplace_back(-1, Scores(r));
    } else {
      const ModelConfig model = o->model.Build();
      TrainConfig train = o->train.Build();
      const SplitKind kind = ParseSplitKind(o->split);
      const std::filesystem::path work =
          o->work.empty() ? std::filesystem::path("folds-" + o->split + "-" + std::to_string(o->folds))
                          : std::filesystem::path(o->work);
      std::error_code ec;
      if (o->rescore && !std::filesystem::is_regular_file(work / "protocol.json", ec)) {
        throw DataError("--rescore: " + work.string() + " has no protocol.json: not a work folder of finished folds");
      }
      std::filesystem::create_directories(work);
      const std::vector<Fold> folds = MakeFolds(Ids(images), o->folds, kind, train.seed, Sources(images));
      CheckFoldProtocol(work, FoldProtocol(images, model, train, o->split, folds));
      if (!o->per_image.empty() && !o->rescore) {
        // Before any training: a finished fold without per-image scores would stop the CSV later.
        for (size_t f = 0; f < folds.size(); ++f) {
          const std::filesystem::path file = work / ("fold" + std::to_string(f) + ".json");
          if (std::filesystem::is_regular_file(file, ec) && !ReadFoldResult(file).contains("per_image")) {
            throw NoPerImageScores(file);
          }
        }
      }
      nlohmann::json per_fold = nlohmann::json::array();
      std::map<std::string, double> correct;
      int total_images = 0, done_folds = 0;
      double model_ms = 0, ms = 0, train_wall = 0;
      const auto t0 = std::chrono::steady_clock::now();
      for (size_t f = 0; f < folds.size(); ++f) {
        const std::filesystem::path result_file = work / ("fold" + std::to_string(f) + ".json");
        const std::filesystem::path ckpt = work / ("fold" + std::to_string(f) + ".pt");
        nlohmann::json result;
        if (std::filesystem::is_regular_file(result_file, ec)) {
          result = ReadFoldResult(result_file);
          if (o->rescore) {
            // The fold's final checkpoint is the model its JSON scored: the same accuracy must come
            // back, or the two do not belong together and nothing is written.
            if (!std::filesystem::is_regular_file(ckpt, ec)) {
              throw DataError("--rescore: " + ckpt.string() + " is missing (fold " + std::to_string(f) +
                              "'s checkpoint)");
            }
            if (!o->quiet) std::fprintf(stderr, "fold %zu/%zu: scoring %s again\n", f + 1, folds.size(), ckpt.c_str());
            auto detector = nets::CreateGraspDetector(ckpt, Options(o->device, o->threads));
            const nets::EvaluationResult r = nets::Evaluate(*detector, Subset(images, folds[f].test));
            const nlohmann::json again = AccuracyJson(r.overall);
            const int stored_images = result.at("images").get<int>();
            if (stored_images != r.overall.images()) {
              throw DataError(internal::Concat("--rescore: fold ", f, " now has ", r.overall.images(),
                                               " test images with labels, ", result_file.string(), " scored ",
                                               stored_images, ": not the same data"));
            }
            for (const auto& [j, a] : again.items()) {
              const double stored = result.at("accuracy").value(j, -1.0);
              if (std::abs(stored - a.get<double>()) > 1e-9) {
                throw DataError(internal::Concat(
                    "--rescore: ", ckpt.string(), " scores ", a.get<double>(), " at J > ", j, " where ",
                    result_file.string(), " says ", stored,
                    ": it does not reproduce the stored scores (another model, or another --eval-device)"));
              }
            }
            result["per_image"] = PerImageJson(Scores(r));
            WriteTextFileAtomic(result_file, result.dump(2) + "\n");
          }
        } else {
          if (o->rescore) continue;  // scores what is finished; trains nothing
          if (train.max_minutes > 0) {
            const double used = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / 60.0;
            if (used >= train.max_minutes) break;
          }
          if (!o->quiet) {
            std::fprintf(stderr, "fold %zu/%zu: training on %zu images, testing on %zu\n", f + 1, folds.size(),
                         folds[f].train.size(), folds[f].test.size());
          }
          Progress progress("", "", "val", o->quiet);
          const std::vector<LabeledImage> test = Subset(images, folds[f].test);
          TrainConfig fold_train = train;  // --max-minutes bounds the whole invocation
          if (train.max_minutes > 0) {
            fold_train.max_minutes =
                train.max_minutes - std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / 60.0;
          }
          const nets::TrainResult tr =
              nets::TrainDetector(model, fold_train, Subset(images, folds[f].train), {}, {ckpt, true}, &progress);
          if (!tr.finished) break;  // time limit: rerun the same command to continue
          auto detector = nets::CreateGraspDetector(ckpt, Options(o->device, o->threads));
          const nets::EvaluationResult r = nets::Evaluate(*detector, test);
          result = {{"fold", f},
                    {"images", r.overall.images()},
                    {"accuracy", AccuracyJson(r.overall)},
                    {"model_ms_per_image", r.model_ms_per_image},
                    {"ms_per_image", r.ms_per_image},
                    {"train_wall_s", tr.wall_s},
                    {"per_folder", EvaluationJson(r)},
                    {"per_image", PerImageJson(Scores(r))}};
          WriteTextFileAtomic(result_file, result.dump(2) + "\n");
        }
        if (!o->per_image.empty()) {
          if (!result.contains("per_image")) {
            throw NoPerImageScores(result_file);
          }
          per_image.emplace_back(static_cast<int>(f), ReadPerImage(result.at("per_image"), result_file.string()));
        }
        result.erase("per_image");  // in foldK.json and --per-image, not in the summary
        per_fold.push_back(result);
        ++done_folds;
        const int n = result.at("images").get<int>();
        total_images += n;
        for (const auto& [j, a] : result.at("accuracy").items()) correct[j] += a.get<double>() * n;
        model_ms += result.at("model_ms_per_image").get<double>() * n;
        ms += result.at("ms_per_image").get<double>() * n;
        train_wall += result.at("train_wall_s").get<double>();
      }
      std::map<std::string, double> accuracy;
      for (const auto& [j, c] : correct) accuracy[j] = total_images ? c / total_images : 0.0;
      out = {{"images", total_images},
             {"split", o->split},
             {"folds", o->folds},
             {"folds_completed", done_folds},
             {"accuracy", accuracy},
             {"model_ms_per_image", total_images ? model_ms / total_images : 0.0},
             {"ms_per_image", total_images ? ms / total_images : 0.0},
             {"train_wall_s", train_wall},
             {"work", work.string()},
             {"per_fold", per_fold}};
      if (o->rescore && done_folds == 0) {
        throw DataError("--rescore: " + work.string() + " has no finished fold (foldK.json) to score again");
      }
      if (done_folds < o->folds && !o->quiet) {
        std::fprintf(stderr, "%d of %d folds done; run the same command again%s to continue\n", done_folds, o->folds,
                     o->rescore ? " without --rescore" : "");
      }
    }
    if (!o->per_image.empty()) WriteTextFileAtomic(o->per_image, PerImageCsv(per_image));
    if (o->json) {
      PrintJson(out);
      return;
    }
    std::printf("images %d, split %s, folds %d\n", out.at("images").get<int>(), out.at("split").get<std::string>().c_str(),
                out.at("folds").get<int>());
    PrintAccuracyTable(out.at("accuracy").get<std::map<std::string, double>>());
    std::printf("model %.1f ms/image, end to end %.1f ms/image\n", out.at("model_ms_per_image").get<double>(),
                out.at("ms_per_image").get<double>());
  });
}

// ------------------------------------------------------------------ detect

void RegisterDetect(CLI::App& app) {
  auto* cmd = app.add_subcommand("detect", "Detect grasps in one RGB image: print the best, optionally draw them");
  struct Opts {
    std::string rgb, model, out, device = "cpu";
    int top = 5, threads = 2;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("RGB", o->rgb, "Image")->required();
  cmd->add_option("--model", o->model, "Checkpoint (default: $GRASPKIT_MODEL or the shipped models/default.pt)");
  cmd->add_option("-o,--out", o->out, "Draw the grasps on the image and write it here (.png)");
  cmd->add_option("--top", o->top, "How many grasps to print and draw")->check(CLI::Range(1, 1000));
  cmd->add_option("--threads", o->threads, "Threads")->check(Positive());
  cmd->add_option("--device", o->device, "cpu | cuda | cuda:N");
  cmd->add_flag("--json", o->json, "Print JSON");
  cmd->callback([o] {
    const cv::Mat image = ReadRgbImage(o->rgb);
    const std::filesystem::path model = ResolveModel(o->model);
    auto detector = nets::CreateGraspDetector(model, Options(o->device, o->threads));
    nets::DetectionTiming timing;
    std::vector<Grasp> grasps = detector->DetectTimed(image, &timing);
    if (static_cast<int>(grasps.size()) > o->top) grasps.resize(o->top);
    if (!o->out.empty()) {
      cv::Mat canvas = image.clone();
      // Draw the best last, so it stays on top.
      std::vector<Grasp> reversed(grasps.rbegin(), grasps.rend());
      DrawGrasps(canvas, reversed);
      WriteImageAtomic(o->out, canvas);
    }
    if (o->json) {
      nlohmann::json list = nlohmann::json::array();
      for (const Grasp& g : grasps) list.push_back(GraspToJson(g));
      PrintJson({{"image", o->rgb},
                 {"model", model.string()},
                 {"grasps", list},
                 {"model_ms", timing.model_ms},
                 {"ms", timing.total_ms},
                 {"output", o->out.empty() ? nlohmann::json(nullptr) : nlohmann::json(o->out)}});
      return;
    }
    std::printf("%s\n%zu grasp(s) in %.1f ms (model %.1f ms)\n", detector->Describe().c_str(), grasps.size(),
                timing.total_ms, timing.model_ms);
    std::printf("%-4s %8s %8s %8s %8s %9s %7s\n", "rank", "x", "y", "w", "h", "theta_deg", "score");
    for (size_t i = 0; i < grasps.size(); ++i) {
      const Grasp& g = grasps[i];
      std::printf("%-4zu %8.1f %8.1f %8.1f %8.1f %9.1f %7.3f\n", i + 1, g.x, g.y, g.w, g.h, g.theta * 180.0 / 3.14159265358979,
                  g.score);
    }
    if (!o->out.empty()) std::printf("drawn to %s\n", o->out.c_str());
  });
}

struct Stats {
  double median = 0, mean = 0, min = 0;
};

Stats Summarise(std::vector<double> v) {
  Stats s;
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  s.median = v[v.size() / 2];
  s.min = v.front();
  for (double x : v) s.mean += x / v.size();
  return s;
}

}  // namespace

void RegisterNets(CLI::App& app) {
  RegisterTrain(app);
  RegisterEval(app);
  RegisterDetect(app);
}

void RegisterBenchDetect(CLI::App& bench) {
  auto* cmd = bench.add_subcommand(
      "detect", "Time grasp detection on a 640x480 image beside a plain ResNet-18 forward pass (same run, same threads)");
  struct Opts {
    std::string model, image, device = "cpu";
    int iterations = 20, threads = 2;
    bool json = false;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--model", o->model, "Checkpoint (default: $GRASPKIT_MODEL or the shipped models/default.pt)");
  cmd->add_option("--image", o->image, "RGB image (default: a seeded random 640x480 image)");
  cmd->add_option("--iterations", o->iterations, "Timed runs of each")->check(CLI::Range(1, 10000));
  cmd->add_option("--threads", o->threads, "Threads")->check(Positive());
  cmd->add_option("--device", o->device, "cpu | cuda | cuda:N");
  cmd->add_flag("--json", o->json, "Print JSON");
  cmd->callback([o] {
    cv::Mat image;
    if (o->image.empty()) {
      image = cv::Mat(480, 640, CV_8UC3);
      cv::theRNG().state = 12345;
      cv::randu(image, 0, 255);
    } else {
      image = ReadRgbImage(o->image);
    }
    const std::filesystem::path model = ResolveModel(o->model);
    const nets::DetectorOptions options = Options(o->device, o->threads);
    auto detector = nets::CreateGraspDetector(model, options);
    for (int i = 0; i < 2; ++i) detector->Detect(image);
    std::vector<double> total, net;
    for (int i = 0; i < o->iterations; ++i) {
      nets::DetectionTiming t;
      detector->DetectTimed(image, &t);
      total.push_back(t.total_ms);
      net.push_back(t.model_ms);
    }
    // Decoding the file is not part of Detect(); with --image it is timed too.
    std::vector<double> decode;
    if (!o->image.empty()) {
      for (int i = 0; i < o->iterations; ++i) {
        const auto t0 = std::chrono::steady_clock::now();
        ReadRgbImage(o->image);
        decode.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
      }
    }
    const double decode_ms = Summarise(decode).median;
    const Stats st = Summarise(total), sn = Summarise(net);
    const double r224 = nets::ReferenceResNet18ForwardMs(224, 224, o->iterations, options);
    const double rfull = nets::ReferenceResNet18ForwardMs(image.rows, image.cols, o->iterations, options);
    const nets::ModelConfig& c = detector->config();
    const std::string size = std::to_string(image.cols) + "x" + std::to_string(image.rows);
    if (o->json) {
      PrintJson({{"model", model.string()},
                 {"detector", detector->Describe()},
                 {"image", size},
                 {"canvas", std::to_string(c.input_width) + "x" + std::to_string(c.input_height)},
                 {"threads", o->threads},
                 {"device", o->device},
                 {"iterations", o->iterations},
                 {"detect_ms", {{"median", st.median}, {"mean", st.mean}, {"min", st.min}}},
                 {"model_ms", {{"median", sn.median}, {"mean", sn.mean}, {"min", sn.min}}},
                 {"decode_ms", o->image.empty() ? nlohmann::json(nullptr) : nlohmann::json(decode_ms)},
                 {"resnet18_224_ms", r224},
                 {"resnet18_full_ms", rfull},
                 {"ratio_to_resnet18_224", st.median / r224},
                 {"ratio_to_resnet18_full", st.median / rfull}});
      return;
    }
    std::printf("%s\nimage %s, %d threads, %d runs (medians)\n", detector->Describe().c_str(), size.c_str(), o->threads,
                o->iterations);
    std::printf("%-34s %9.1f ms\n", "detect, end to end", st.median);
    std::printf("%-34s %9.1f ms\n", "  of which the network", sn.median);
    if (!o->image.empty()) std::printf("%-34s %9.1f ms\n", "decoding the image file (not above)", decode_ms);
    std::printf("%-34s %9.1f ms   (detect / this = %.2f)\n", "ResNet-18 forward, 224x224", r224, st.median / r224);
    std::printf("%-34s %9.1f ms   (detect / this = %.2f)\n", ("ResNet-18 forward, " + size).c_str(), rfull,
                st.median / rfull);
  });
}

#else  // built without GRASPKIT_WITH_NETS

void RegisterNets(CLI::App& app) {
  for (const char* name : {"train", "eval", "detect"}) {
    auto* cmd = app.add_subcommand(name, "(not built: configure with -DGRASPKIT_WITH_NETS=ON)");
    cmd->allow_extras();
    cmd->callback([name] {
      throw UsageError(std::string("graspkit ") + name + ": built without the detector (-DGRASPKIT_WITH_NETS=OFF)");
    });
  }
}

void RegisterBenchDetect(CLI::App& bench) {
  auto* cmd = bench.add_subcommand("detect", "(not built: configure with -DGRASPKIT_WITH_NETS=ON)");
  cmd->allow_extras();
  cmd->callback([] { throw UsageError("graspkit bench detect: built without the detector (-DGRASPKIT_WITH_NETS=OFF)"); });
}

#endif

}  // namespace graspkit::cli
