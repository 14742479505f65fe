// Checkpoints (checkpoint.h), inference on one image, and the LibTorch GraspDetector behind
// grasp_detector.h: one translation unit (LibTorch headers are slow to compile).
#include <algorithm>
#include <array>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <random>
#include <sstream>

#include <nlohmann/json.hpp>
#include <torch/cuda.h>
#include <torch/torch.h>

#include "graspkit/config/json_config.h"
#include "graspkit/core/checksum.h"
#include "graspkit/core/error.h"
#include "graspkit/core/file_io.h"
#include "nets/checkpoint.h"
#include "graspkit/nets/grasp_detector.h"
#include "nets/image_tensor.h"
#include "graspkit/nets/letterbox.h"

namespace graspkit::nets {
namespace {

constexpr const char* kFormat = "graspkit-grasp-rcnn-1";

using Clock = std::chrono::steady_clock;
double MsSince(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

int64_t CountParameters(GraspRcnn& model) {
  int64_t n = 0;
  for (const torch::Tensor& p : model->parameters()) n += p.numel();
  return n;
}

std::string FirstLine(const std::string& s) {
  const size_t n = s.find('\n');
  return n == std::string::npos ? s : s.substr(0, n);
}

// A LibTorch message on one line, at most 160 characters (some start with a line break).
std::string Brief(const std::string& s) {
  const std::string line = OneLine(s);
  return line.size() > 160 ? line.substr(0, 160) + "..." : line;
}

nlohmann::json LossToJson(const LossValues& l) {
  return {{"total", l.total},
          {"rpn_objectness", l.rpn_objectness},
          {"rpn_box", l.rpn_box},
          {"head_class", l.head_class},
          {"head_box", l.head_box},
          {"segmentation", l.segmentation},
          {"center", l.center}};
}

LossValues LossFromJson(const nlohmann::json& j) {
  LossValues l;
  l.total = j.at("total").get<double>();
  l.rpn_objectness = j.at("rpn_objectness").get<double>();
  l.rpn_box = j.at("rpn_box").get<double>();
  l.head_class = j.at("head_class").get<double>();
  l.head_box = j.at("head_box").get<double>();
  // Absent in checkpoints written before stage 2.
  l.segmentation = j.value("segmentation", 0.0);
  l.center = j.value("center", 0.0);
  return l;
}

nlohmann::json StateToJson(const TrainState& s) {
  nlohmann::json history = nlohmann::json::array();
  for (const EpochRecord& r : s.history) {
    history.push_back({{"epoch", r.epoch},
                       {"step", r.step},
                       {"lr", r.lr},
                       {"loss", LossToJson(r.loss)},
                       {"wall_s", r.wall_s},
                       {"monitor_images", r.monitor_images},
                       {"monitor_accuracy", r.monitor_accuracy}});
  }
  return {{"config", ToJson(s.config)},   {"epoch", s.epoch}, {"iteration_in_epoch", s.iteration_in_epoch},
          {"step", s.step},               {"wall_s", s.wall_s}, {"finished", s.finished},
          {"history", history}};
}

TrainState StateFromJson(const nlohmann::json& j, const std::string& what) {
  try {
    TrainState s;
    s.config = TrainConfigFromJson(j.at("config"), what + ": train config");
    s.epoch = j.at("epoch").get<int>();
    s.iteration_in_epoch = j.at("iteration_in_epoch").get<int>();
    s.step = j.at("step").get<std::int64_t>();
    s.wall_s = j.at("wall_s").get<double>();
    s.finished = j.at("finished").get<bool>();
    for (const auto& h : j.at("history")) {
      EpochRecord r;
      r.epoch = h.at("epoch").get<int>();
      r.step = h.at("step").get<std::int64_t>();
      r.lr = h.at("lr").get<double>();
      r.loss = LossFromJson(h.at("loss"));
      r.wall_s = h.at("wall_s").get<double>();
      r.monitor_images = h.at("monitor_images").get<int>();
      r.monitor_accuracy = h.at("monitor_accuracy").get<std::map<std::string, double>>();
      s.history.push_back(r);
    }
    return s;
  } catch (const nlohmann::json::exception& e) {
    throw DataError(what + ": bad train state: " + e.what());
  }
}

// --- the archive's own integrity: LibTorch's zip reader (miniz built without its CRC checks)
// accepts flipped bytes, which then load as garbage weights. A torch::serialize archive is a zip
// whose entries are STORED; every entry's CRC-32 is checked here before LibTorch sees the bytes.

// Little-endian fields of a zip structure, bounds-checked against the whole file.
class ZipBytes {
 public:
  ZipBytes(const std::string& bytes, const std::filesystem::path& path) : b_(bytes), path_(path) {}
  size_t size() const { return b_.size(); }
  const char* at(std::uint64_t offset, std::uint64_t n) const {
    Require(offset <= b_.size() && n <= b_.size() - offset, "truncated: a zip record lies past the end of the file");
    return b_.data() + offset;
  }
  std::uint64_t U(std::uint64_t offset, int bytes) const {
    const char* p = at(offset, static_cast<std::uint64_t>(bytes));
    std::uint64_t v = 0;
    for (int i = bytes - 1; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(p[i]);
    return v;
  }
  bool Signature(std::uint64_t offset, std::uint32_t sig) const {
    return offset <= b_.size() && b_.size() - offset >= 4 && U(offset, 4) == sig;
  }
  void Require(bool ok, const std::string& what) const {
    if (!ok) throw DataError(path_.string() + ": corrupt checkpoint (" + what + ")");
  }

 private:
  const std::string& b_;
  const std::filesystem::path& path_;
};

// An entry name for a message: printable ASCII, at most 80 characters.
std::string PrintableName(const char* p, size_t n) {
  std::string out;
  for (size_t i = 0; i < n && out.size() < 80; ++i) out += (p[i] >= 0x20 && p[i] < 0x7F) ? p[i] : '?';
  return n > 80 ? out + "..." : out;
}

// Checks the zip structure of a LibTorch archive and the CRC-32 of every STORED entry.
// @pre `bytes` starts with a zip local header.
void VerifyZipArchive(const std::string& bytes, const std::filesystem::path& path) {
  const ZipBytes z(bytes, path);
  constexpr std::uint32_t kEnd = 0x06054b50, kEnd64 = 0x06064b50, kLocator64 = 0x07064b50;
  constexpr std::uint32_t kCentral = 0x02014b50, kLocal = 0x04034b50;
  // The end record is the last 22 bytes, or fewer than 64 KiB earlier with a comment.
  std::uint64_t end = std::string::npos;
  if (z.size() >= 22) {
    const std::uint64_t lowest = z.size() >= 22 + 65535 ? z.size() - 22 - 65535 : 0;
    for (std::uint64_t o = z.size() - 22 + 1; o-- > lowest;) {
      if (z.Signature(o, kEnd)) {
        end = o;
        break;
      }
    }
  }
  z.Require(end != std::string::npos, "truncated: no zip end record");
  std::uint64_t count = z.U(end + 10, 2), cd_size = z.U(end + 12, 4), cd_offset = z.U(end + 16, 4);
  if (count == 0xFFFF || cd_size == 0xFFFFFFFF || cd_offset == 0xFFFFFFFF) {
    z.Require(end >= 20 && z.Signature(end - 20, kLocator64), "no zip64 end record locator");
    const std::uint64_t end64 = z.U(end - 20 + 8, 8);
    z.Require(z.Signature(end64, kEnd64), "bad zip64 end record");
    count = z.U(end64 + 32, 8);
    cd_size = z.U(end64 + 40, 8);
    cd_offset = z.U(end64 + 48, 8);
  }
  z.Require(cd_offset <= z.size() && cd_size <= z.size() - cd_offset, "truncated: the zip directory lies past the end");
  std::uint64_t o = cd_offset;
  for (std::uint64_t i = 0; i < count; ++i) {
    z.Require(z.Signature(o, kCentral), "zip directory entry " + std::to_string(i) + " is damaged");
    const std::uint64_t method = z.U(o + 10, 2), crc = z.U(o + 16, 4);
    std::uint64_t comp = z.U(o + 20, 4), plain = z.U(o + 24, 4), local = z.U(o + 42, 4);
    const std::uint64_t name_len = z.U(o + 28, 2), extra_len = z.U(o + 30, 2), comment_len = z.U(o + 32, 2);
    const std::string name = PrintableName(z.at(o + 46, name_len), name_len);
    // zip64: the fields that read 0xFFFFFFFF follow in the extra field 0x0001, in this order.
    for (std::uint64_t e = o + 46 + name_len; e + 4 <= o + 46 + name_len + extra_len;) {
      const std::uint64_t id = z.U(e, 2), len = z.U(e + 2, 2);
      if (id == 0x0001) {
        std::uint64_t f = e + 4;
        const std::uint64_t f_end = f + len;
        for (std::uint64_t* field : {&plain, &comp, &local}) {
          if (*field == 0xFFFFFFFF && f + 8 <= f_end) {
            *field = z.U(f, 8);
            f += 8;
          }
        }
      }
      e += 4 + len;
    }
    z.Require(z.Signature(local, kLocal), "entry " + name + " has no local header");
    const std::uint64_t data = local + 30 + z.U(local + 26, 2) + z.U(local + 28, 2);
    if (method == 0) {
      z.Require(comp == plain, "entry " + name + " has inconsistent sizes");
      z.Require(static_cast<std::uint32_t>(crc) == Crc32(z.at(data, comp), comp),
                "entry " + name + " fails its CRC check");
    } else {
      z.at(data, comp);  // a compressed entry (not written by LibTorch): LibTorch checks it
    }
    o += 46 + name_len + extra_len + comment_len;
  }
  z.Require(o <= cd_offset + cd_size, "the zip directory is damaged");
}

torch::serialize::InputArchive OpenArchive(const std::filesystem::path& path, torch::Device device) {
  std::error_code ec;
  GRASPKIT_CHECK_DATA(std::filesystem::is_regular_file(path, ec), "checkpoint not found: ", path.string());
  const std::string bytes = ReadFileToString(path);
  GRASPKIT_CHECK_DATA(bytes.size() >= 4 && std::memcmp(bytes.data(), "PK\x03\x04", 4) == 0, "checkpoint ",
                      path.string(), ": not a LibTorch archive (no zip header)");
  VerifyZipArchive(bytes, path);
  torch::serialize::InputArchive archive;
  try {
    archive.load_from(bytes.data(), bytes.size(), device);
  } catch (const std::exception& e) {  // c10::Error, and TorchScript's ErrorReport for a damaged name
    throw DataError(path.string() + ": corrupt checkpoint (LibTorch cannot read it: " + Brief(e.what()) + ")");
  }
  c10::IValue format;
  GRASPKIT_CHECK_DATA(archive.try_read("format", format) && format.isString() && format.toStringRef() == kFormat,
                      "checkpoint ", path.string(), ": not a graspkit grasp-detector checkpoint (expected format \"",
                      kFormat, "\")");
  return archive;
}

ModelConfig ReadConfig(torch::serialize::InputArchive& archive, const std::filesystem::path& path) {
  c10::IValue v;
  GRASPKIT_CHECK_DATA(archive.try_read("model_config", v) && v.isString(), "checkpoint ", path.string(),
                      ": no model_config");
  return ModelConfigFromJson(ParseJson(v.toStringRef(), path.string() + ": model_config"),
                             "checkpoint " + path.string() + ": model_config");
}

// Casts the floating-point parameters and buffers of `model` to `dtype` (integer buffers such as
// BN's num_batches_tracked stay as they are).
void CastFloating(GraspRcnn& model, torch::ScalarType dtype) {
  torch::NoGradGuard no_grad;
  for (auto& p : model->named_parameters()) {
    if (p.value().scalar_type() != dtype) p.value().set_data(p.value().to(dtype));
  }
  for (auto& b : model->named_buffers()) {
    if (b.value().is_floating_point() && b.value().scalar_type() != dtype) b.value().set_data(b.value().to(dtype));
  }
}

void ReadWeights(torch::serialize::InputArchive& archive, GraspRcnn& model, const std::filesystem::path& path) {
  torch::serialize::InputArchive weights;
  GRASPKIT_CHECK_DATA(archive.try_read("model", weights), "checkpoint ", path.string(), ": no weights");
  // Exported models store float16 weights (ExportModel); LibTorch loads a tensor in place, so the
  // model takes the stored type first and computes in float32 afterwards.
  c10::IValue dtype;
  const bool half = archive.try_read("weights_dtype", dtype) && dtype.isString() && dtype.toStringRef() == "float16";
  if (half) CastFloating(model, torch::kHalf);
  try {
    model->load(weights);
  } catch (const std::exception& e) {
    throw DataError("checkpoint " + path.string() + ": the weights do not fit the model configuration (" +
                    FirstLine(e.what()) + ")");
  }
  if (half) CastFloating(model, torch::kFloat32);
  // A CRC-valid archive can still hold NaN or inf weights (written by a diverged run).
  torch::NoGradGuard no_grad;
  auto check_finite = [&](const std::string& name, const torch::Tensor& t) {
    GRASPKIT_CHECK_DATA(!t.is_floating_point() || torch::isfinite(t).all().item<bool>(), path.string(),
                        ": corrupt checkpoint (weight ", name, " is not finite)");
  };
  for (const auto& p : model->named_parameters()) check_finite(p.key(), p.value());
  for (const auto& b : model->named_buffers()) check_finite(b.key(), b.value());
}

// The LibTorch backend of GraspDetector.
class TorchGraspDetector final : public GraspDetector {
 public:
  TorchGraspDetector(GraspRcnn model, torch::Device device, std::string source)
      : model_(std::move(model)), device_(device), description_(DescribeModel(model_, device_, source)) {
    model_->eval();
  }

  std::vector<Grasp> DetectTimed(const cv::Mat& bgr, DetectionTiming* timing) override {
    return DetectAll(bgr, timing).grasps;
  }

  DetectionOutput DetectAll(const cv::Mat& bgr, DetectionTiming* timing) override {
    const auto t0 = Clock::now();
    double model_ms = 0;
    DetectionOutput out = DetectAllWithModel(model_, bgr, device_, &model_ms);
    if (timing) {
      timing->model_ms = model_ms;
      timing->total_ms = MsSince(t0);
    }
    return out;
  }

  bool HasSegmentation() const override { return model_->has_segmentation(); }
  bool HasObjectBoxes() const override { return model_->has_center(); }

  std::string Describe() const override { return description_; }

  const ModelConfig& config() const override { return model_->config(); }

 private:
  // Once, at construction: graspkit serve puts it into every Detect answer. The count is the
  // loaded model's own: ParameterCount(config) builds (and initialises) a second model, ~20 ms.
  static std::string DescribeModel(GraspRcnn& model, torch::Device device, const std::string& source) {
    const ModelConfig& c = model->config();
    std::ostringstream os;
    os << "Faster R-CNN grasp detector: ResNet-" << c.backbone_depth << " ×" << c.backbone_width << " + "
       << ToString(c.pyramid) << " (" << c.pyramid_channels << " ch), " << c.angle_bins << " angle bins, input "
       << c.input_width << "x" << c.input_height
       << (c.segmentation_channels > 0 ? ", ASPP segmentation" : "") << (c.center_channels > 0 ? ", R-CenterNet" : "")
       << (c.center_backbone_channels > 0 ? " (own backbone)" : "")
       << ", " << CountParameters(model) << " parameters, on "
       << device.str() << " (" << source << ")";
    return os.str();
  }

  GraspRcnn model_;
  torch::Device device_;
  std::string description_;
};

}  // namespace

torch::Device ParseDevice(const std::string& name) {
  if (name == "cpu") return torch::kCPU;
  if (name == "cuda" || name.rfind("cuda:", 0) == 0) {
    GRASPKIT_CHECK_ARG(torch::cuda::is_available(), "device \"", name,
                       "\": this LibTorch has no CUDA device (built without CUDA, or no GPU visible)");
    try {
      return torch::Device(name);
    } catch (const c10::Error&) {
      throw std::invalid_argument("device: cannot parse \"" + name + "\"");
    }
  }
  throw std::invalid_argument("device: expected \"cpu\", \"cuda\" or \"cuda:N\", got \"" + name + "\"");
}

void SaveCheckpoint(const std::filesystem::path& path, GraspRcnn& model, const TrainState* state,
                    torch::optim::Optimizer* optimizer) {
  torch::serialize::OutputArchive archive;
  archive.write("format", c10::IValue(std::string(kFormat)));
  archive.write("model_config", c10::IValue(ToJson(model->config()).dump()));
  torch::serialize::OutputArchive weights;
  model->save(weights);
  archive.write("model", weights);
  const bool half = !model->parameters().empty() && model->parameters().front().scalar_type() == torch::kHalf;
  archive.write("weights_dtype", c10::IValue(std::string(half ? "float16" : "float32")));
  if (state) archive.write("train_state", c10::IValue(StateToJson(*state).dump()));
  if (optimizer) {
    torch::serialize::OutputArchive opt;
    optimizer->save(opt);
    archive.write("optimizer", opt);
  }
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
  RemoveStaleTemporaries(path);  // left by a run killed mid-write
  WriteFileAtomic(path, [&](const std::filesystem::path& tmp) {
    try {
      archive.save_to(tmp.string());
    } catch (const std::exception& e) {
      throw DataError("cannot write checkpoint " + path.string() + ": " + FirstLine(e.what()));
    }
  });
}

LoadedCheckpoint LoadCheckpoint(const std::filesystem::path& path, torch::Device device, const InferenceEdit& edit) {
  torch::serialize::InputArchive archive = OpenArchive(path, torch::kCPU);
  ModelConfig config = ReadConfig(archive, path);
  if (edit) {
    const ModelConfig stored = config;
    edit(config);
    // Checked in every build type (an assert is compiled out of the Release build, the only one
    // `make` makes): weights loaded into another architecture would fail far from the cause.
    const std::vector<std::string> changed = ArchitectureDifferences(stored, config);
    GRASPKIT_CHECK_ARG(changed.empty(), "checkpoint ", path.string(),
                       ": an inference edit may not change the architecture, but changed ", changed.front());
  }
  LoadedCheckpoint out;
  out.model = GraspRcnn(config);
  ReadWeights(archive, out.model, path);
  c10::IValue state;
  if (archive.try_read("train_state", state) && state.isString()) {
    out.state = StateFromJson(ParseJson(state.toStringRef(), path.string() + ": train_state"),
                              "checkpoint " + path.string());
  }
  out.model->to(device);
  out.model->eval();
  return out;
}

void LoadWeightsInto(GraspRcnn& model, const std::filesystem::path& path) {
  torch::serialize::InputArchive archive = OpenArchive(path, torch::kCPU);
  const ModelConfig stored = ReadConfig(archive, path);
  const std::vector<std::string> diffs = ArchitectureDifferences(stored, model->config());
  if (!diffs.empty()) {
    std::string msg = "checkpoint " + path.string() + " does not match the model (checkpoint vs model): ";
    for (size_t i = 0; i < diffs.size(); ++i) msg += (i ? "; " : "") + diffs[i];
    throw DataError(msg);
  }
  const torch::Device device = model->parameters().empty() ? torch::Device(torch::kCPU)
                                                            : model->parameters().front().device();
  model->to(torch::kCPU);
  ReadWeights(archive, model, path);
  model->to(device);
}

void LoadOptimizerState(torch::optim::Optimizer& optimizer, const std::filesystem::path& path, torch::Device device) {
  torch::serialize::InputArchive archive = OpenArchive(path, device);
  torch::serialize::InputArchive opt;
  GRASPKIT_CHECK_DATA(archive.try_read("optimizer", opt), "checkpoint ", path.string(),
                      ": no optimiser state (not a training checkpoint)");
  try {
    optimizer.load(opt);
  } catch (const c10::Error& e) {
    throw DataError("checkpoint " + path.string() + ": optimiser state does not fit (" + FirstLine(e.what()) + ")");
  }
}

DetectionOutput DetectAllWithModel(GraspRcnn& model, const cv::Mat& bgr, torch::Device device, double* model_ms) {
  GRASPKIT_CHECK_ARG(!bgr.empty(), "Detect: expected a non-empty image");
  GRASPKIT_CHECK_ARG(bgr.type() == CV_8UC3, "Detect: expected an 8-bit 3-channel BGR image (CV_8UC3), got type ",
                     bgr.type());
  torch::NoGradGuard no_grad;
  const ModelConfig& c = model->config();
  const cv::Size canvas(c.input_width, c.input_height);
  const Letterbox box = FitLetterbox(bgr.size(), canvas);
  const cv::Mat input = ApplyLetterbox(bgr, box, canvas, FillColour(c));
  const PixelNormalization norm = PixelNormalizationOf(c);
  const torch::Tensor x = BgrImageToTensor(input, norm).unsqueeze(0).to(device);
  const auto t0 = Clock::now();
  const std::vector<RawDetections> d = model->Detect(x);
  DetectionOutput out;
  out.grasps = DetectionsToGrasps(d.front(), c.angle_bins);  // copies to the CPU
  torch::Tensor probability;
  if (d.front().object_logits.defined()) {
    probability = torch::sigmoid(d.front().object_logits).to(torch::kCPU, torch::kFloat32).contiguous();
  }
  if (model_ms) *model_ms = MsSince(t0);
  for (Grasp& g : out.grasps) g = CanvasToImage(g, box);
  if (probability.defined()) {
    const cv::Mat on_canvas(canvas, CV_32FC1, probability.data_ptr<float>());
    out.object_probability = CanvasMapToImage(on_canvas, box, bgr.size());
  }
  for (const RotatedBox& b : d.front().object_boxes) out.object_boxes.push_back(CanvasToImage(b, box));
  return out;
}

std::vector<Grasp> DetectWithModel(GraspRcnn& model, const cv::Mat& bgr, torch::Device device, double* model_ms) {
  return DetectAllWithModel(model, bgr, device, model_ms).grasps;
}

std::unique_ptr<GraspDetector> CreateGraspDetector(const std::filesystem::path& checkpoint,
                                                   const DetectorOptions& options) {
  GRASPKIT_CHECK_ARG(options.threads >= 1, "threads: expected ≥ 1, got ", options.threads);
  GRASPKIT_CHECK_ARG(options.max_detections >= 0, "max_detections: expected ≥ 0, got ", options.max_detections);
  const torch::Device device = ParseDevice(options.device);
  at::set_num_threads(options.threads);
  InferenceEdit edit;
  if (options.max_detections > 0) {
    edit = [&](ModelConfig& c) { c.detections_per_image = options.max_detections; };
  }
  GraspRcnn model = LoadCheckpoint(checkpoint, torch::kCPU, edit).model;
  model->to(device);
  return std::make_unique<TorchGraspDetector>(model, device, checkpoint.filename().string());
}

void ExportModel(const std::filesystem::path& checkpoint, const std::filesystem::path& out, bool half) {
  LoadedCheckpoint loaded = LoadCheckpoint(checkpoint, torch::kCPU);
  if (half) CastFloating(loaded.model, torch::kHalf);
  SaveCheckpoint(out, loaded.model);
}

ModelConfig ReadCheckpointConfig(const std::filesystem::path& checkpoint) {
  torch::serialize::InputArchive archive = OpenArchive(checkpoint, torch::kCPU);
  return ReadConfig(archive, checkpoint);
}

int64_t ParameterCount(const ModelConfig& config) {
  GraspRcnn model(config);
  return CountParameters(model);
}

double ReferenceResNet18ForwardMs(int height, int width, int iterations, const DetectorOptions& options) {
  GRASPKIT_CHECK_ARG(height >= 32 && width >= 32, "reference input: expected at least 32x32, got ", width, "x", height);
  GRASPKIT_CHECK_ARG(iterations >= 1, "iterations: expected ≥ 1, got ", iterations);
  const torch::Device device = ParseDevice(options.device);
  at::set_num_threads(options.threads);
  torch::NoGradGuard no_grad;
  ResNet net(ResNetOptions{18, 1.0, 1000});
  net->to(device);
  net->eval();
  const torch::Tensor x = torch::randn({1, 3, height, width}).to(device);
  for (int i = 0; i < 2; ++i) net->Classify(x).to(torch::kCPU);
  std::vector<double> ms;
  for (int i = 0; i < iterations; ++i) {
    const auto t0 = Clock::now();
    net->Classify(x).to(torch::kCPU);  // the copy waits for a GPU
    ms.push_back(MsSince(t0));
  }
  std::nth_element(ms.begin(), ms.begin() + ms.size() / 2, ms.end());
  return ms[ms.size() / 2];
}

}  // namespace graspkit::nets
