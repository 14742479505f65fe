// torchvision's ResNet weights into graspkit's backbone (torchvision_resnet.h, train.h).
#include "nets/torchvision_resnet.h"

#include <torch/torch.h>

#include <cmath>
#include <map>
#include <sstream>
#include <stdexcept>

#include "graspkit/core/error.h"
#include "nets/torch_state_dict.h"

namespace graspkit::nets {
namespace {

std::string Shape(const torch::Tensor& t) {
  std::ostringstream s;
  s << t.sizes();
  return s.str();
}

std::string List(const std::vector<double>& v) {
  std::ostringstream s;
  for (std::size_t k = 0; k < v.size(); ++k) s << (k ? ", " : "") << v[k];
  return s.str();
}

// torchvision's transforms.Normalize for its ImageNet weights, RGB.
const std::vector<double> kImageNetMean{0.485, 0.456, 0.406};
const std::vector<double> kImageNetStd{0.229, 0.224, 0.225};

bool Same(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t k = 0; k < a.size(); ++k) {
    if (std::abs(a[k] - b[k]) > 1e-6) return false;
  }
  return true;
}

}  // namespace

std::string TorchvisionResNetName(const std::string& name) {
  const auto starts = [&](const char* p) { return name.rfind(p, 0) == 0; };
  if (name == "stem_conv.weight") return "conv1.weight";
  if (starts("stem_bn.")) {
    const std::string field = name.substr(8);
    if (field == "weight" || field == "bias" || field == "running_mean" || field == "running_var" ||
        field == "num_batches_tracked") {
      return "bn1." + field;
    }
  }
  if (starts("layer1.") || starts("layer2.") || starts("layer3.") || starts("layer4.")) return name;
  throw std::invalid_argument("TorchvisionResNetName: not a tensor of graspkit's ResNet backbone: \"" + name +
                              "\"");
}

BackboneWeightsReport LoadTorchvisionResNet(const ModelConfig& model, ResNetImpl& backbone,
                                            const std::string& path) {
  GRASPKIT_CHECK_ARG(backbone.options().num_classes == 0,
                     "LoadTorchvisionResNet: expected a backbone without a "
                     "classifier, got num_classes ",
                     backbone.options().num_classes);
  const std::string what = "backbone weights " + path;
  GRASPKIT_CHECK_DATA(
      backbone.options().width == 1.0, what,
      ": torchvision's ResNet weights have backbone_width 1 (64/128/256/512 channels); the model has ",
      backbone.options().width, " (train with --width 1)");
  GRASPKIT_CHECK_DATA(Same(model.pixel_mean, kImageNetMean) && Same(model.pixel_std, kImageNetStd), what,
                      ": torchvision's weights expect ImageNet's RGB normalisation, pixel_mean [",
                      List(kImageNetMean), "] and pixel_std [", List(kImageNetStd), "]; the model has [",
                      List(model.pixel_mean), "] and [", List(model.pixel_std), "]");

  const std::vector<NamedTensor> file = ReadTorchStateDict(path, what);
  std::map<std::string, torch::Tensor> by_name;
  for (const auto& [name, t] : file) by_name[name] = t;

  // The backbone's tensors in its own order, each with the file's tensor of the same name.
  std::vector<std::pair<torch::Tensor, torch::Tensor>> copies;  // (model's, file's)
  std::map<std::string, bool> used;
  auto take = [&](const std::string& name, const torch::Tensor& target) {
    const std::string tv = TorchvisionResNetName(name);
    const auto it = by_name.find(tv);
    GRASPKIT_CHECK_DATA(it != by_name.end(), what, ": no tensor ", tv);
    GRASPKIT_CHECK_DATA(it->second.sizes() == target.sizes(), what, ": ", tv, " has shape ",
                        Shape(it->second), ", the model's (depth ", backbone.options().depth, ") is ",
                        Shape(target));
    copies.emplace_back(target, it->second);
    used[tv] = true;
  };
  for (const auto& p : backbone.named_parameters(/*recurse=*/true)) take(p.key(), p.value());
  for (const auto& b : backbone.named_buffers(/*recurse=*/true)) take(b.key(), b.value());

  BackboneWeightsReport report;
  std::vector<std::string> extra;
  for (const auto& [name, t] : file) {
    if (used.count(name)) continue;
    if (name.rfind("fc.", 0) == 0) {
      report.unused.push_back(name);
    } else {
      extra.push_back(name);
    }
  }
  if (!extra.empty()) {
    std::string list;
    for (std::size_t k = 0; k < std::min<std::size_t>(extra.size(), 3); ++k)
      list += (k ? ", " : "") + extra[k];
    if (extra.size() > 3) list += ", ...";
    throw DataError(what + ": " + std::to_string(extra.size()) + " tensor(s) a depth-" +
                    std::to_string(backbone.options().depth) +
                    " backbone does not have (another depth?): " + list);
  }

  torch::NoGradGuard no_grad;
  for (auto& [target, source] : copies) target.copy_(source);
  report.tensors_loaded = static_cast<int>(copies.size());
  return report;
}

BackboneWeightsReport CheckBackboneWeights(const ModelConfig& model, const TrainConfig& train_config) {
  if (train_config.backbone_weights.empty()) return {};
  // A backbone of the model's depth and width: its names and shapes are what the file must match.
  ResNet backbone(ResNetOptions{model.backbone_depth, model.backbone_width, 0});
  return LoadTorchvisionResNet(model, *backbone, train_config.backbone_weights);
}

}  // namespace graspkit::nets
