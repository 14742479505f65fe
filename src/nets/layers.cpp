// The backbone (resnet.h) and the pyramids (pyramid.h): one translation unit for the layers
// (LibTorch headers are slow to compile, so the torch sources are few and grouped by layer).
#include <cmath>
#include <stdexcept>

#include <torch/torch.h>

#include "graspkit/core/error.h"
#include "nets/conv.h"
#include "nets/pyramid.h"
#include "nets/resnet.h"

namespace graspkit::nets {

namespace nn = torch::nn;
namespace F = torch::nn::functional;

namespace {

FastConv2d Conv(int64_t in, int64_t out, int64_t kernel, int64_t stride = 1, bool bias = false) {
  return FastConv2d(in, out, kernel, stride, kernel / 2, bias);
}

// conv (no bias) + batch norm (+ ReLU).
nn::Sequential ConvBn(int64_t in, int64_t out, int64_t kernel, int64_t stride, bool relu) {
  nn::Sequential s(Conv(in, out, kernel, stride), nn::BatchNorm2d(out));
  if (relu) s->push_back(nn::ReLU(nn::ReLUOptions(true)));
  return s;
}

// He (fan-out) initialisation of convolutions, BN at (1, 0), as torchvision's ResNet.
void InitWeights(nn::Module& module) {
  torch::NoGradGuard no_grad;
  for (auto& m : module.modules(/*include_self=*/false)) {
    if (auto* conv = m->as<nn::Conv2d>()) {
      nn::init::kaiming_normal_(conv->weight, 0.0, torch::kFanOut, torch::kReLU);
      if (conv->bias.defined()) nn::init::zeros_(conv->bias);
    } else if (auto* bn = m->as<nn::BatchNorm2d>()) {
      nn::init::ones_(bn->weight);
      nn::init::zeros_(bn->bias);
    }
  }
}

torch::Tensor ResizeTo(const torch::Tensor& x, torch::IntArrayRef size) {
  if (x.size(2) == size[0] && x.size(3) == size[1]) return x;
  if (x.size(2) >= size[0] && x.size(3) >= size[1]) {
    return F::adaptive_max_pool2d(x, F::AdaptiveMaxPool2dFuncOptions({size[0], size[1]}));
  }
  return F::interpolate(x, F::InterpolateFuncOptions()
                               .size(std::vector<int64_t>{size[0], size[1]})
                               .mode(torch::kNearest));
}

}  // namespace

// ---------------------------------------------------------------- convolution

FastConv2dImpl::FastConv2dImpl(int64_t in_channels, int64_t out_channels, int64_t kernel, int64_t stride,
                               int64_t padding, bool bias)
    : nn::Conv2dImpl(nn::Conv2dOptions(in_channels, out_channels, kernel).stride(stride).padding(padding).bias(bias)),
      stride_(stride),
      padding_(padding) {}

torch::Tensor FastConv2dImpl::forward(const torch::Tensor& x) {
  if (x.dim() == 4 && x.size(0) == 1 && x.device().is_cpu() && x.scalar_type() == torch::kFloat32 &&
      weight.scalar_type() == torch::kFloat32 && !torch::GradMode::is_enabled() && at::hasMKLDNN()) {
    const c10::optional<torch::Tensor> b = bias.defined() ? c10::optional<torch::Tensor>(bias) : c10::nullopt;
    return at::mkldnn_convolution(x.contiguous(), weight, b, {padding_, padding_}, {stride_, stride_}, {1, 1}, 1);
  }
  return nn::Conv2dImpl::forward(x);
}

int64_t ScaledChannels(int64_t base, double width) {
  const int64_t c = static_cast<int64_t>(std::lround(base * width / 8.0)) * 8;
  return std::max<int64_t>(8, c);
}

// ---------------------------------------------------------------- blocks

BasicBlockImpl::BasicBlockImpl(int64_t in_channels, int64_t channels, int64_t stride) {
  conv1_ = register_module("conv1", Conv(in_channels, channels, 3, stride));
  bn1_ = register_module("bn1", nn::BatchNorm2d(channels));
  conv2_ = register_module("conv2", Conv(channels, channels, 3));
  bn2_ = register_module("bn2", nn::BatchNorm2d(channels));
  if (stride != 1 || in_channels != channels) {
    downsample_ = register_module("downsample", nn::Sequential(Conv(in_channels, channels, 1, stride),
                                                               nn::BatchNorm2d(channels)));
  }
}

void BasicBlockImpl::ZeroInitResidual() {
  torch::NoGradGuard no_grad;
  bn2_->weight.zero_();
}

torch::Tensor BasicBlockImpl::forward(const torch::Tensor& x) {
  torch::Tensor y = torch::relu(bn1_(conv1_(x)));
  y = bn2_(conv2_(y));
  return torch::relu(y + (downsample_ ? downsample_->forward(x) : x));
}

BottleneckImpl::BottleneckImpl(int64_t in_channels, int64_t channels, int64_t stride) {
  const int64_t out = channels * kExpansion;
  conv1_ = register_module("conv1", Conv(in_channels, channels, 1));
  bn1_ = register_module("bn1", nn::BatchNorm2d(channels));
  conv2_ = register_module("conv2", Conv(channels, channels, 3, stride));
  bn2_ = register_module("bn2", nn::BatchNorm2d(channels));
  conv3_ = register_module("conv3", Conv(channels, out, 1));
  bn3_ = register_module("bn3", nn::BatchNorm2d(out));
  if (stride != 1 || in_channels != out) {
    downsample_ =
        register_module("downsample", nn::Sequential(Conv(in_channels, out, 1, stride), nn::BatchNorm2d(out)));
  }
}

void BottleneckImpl::ZeroInitResidual() {
  torch::NoGradGuard no_grad;
  bn3_->weight.zero_();
}

torch::Tensor BottleneckImpl::forward(const torch::Tensor& x) {
  torch::Tensor y = torch::relu(bn1_(conv1_(x)));
  y = torch::relu(bn2_(conv2_(y)));
  y = bn3_(conv3_(y));
  return torch::relu(y + (downsample_ ? downsample_->forward(x) : x));
}

// ---------------------------------------------------------------- ResNet

ResNetImpl::ResNetImpl(const ResNetOptions& options) : options_(options) {
  std::vector<int> blocks;
  switch (options.depth) {
    case 18:
      blocks = {2, 2, 2, 2};
      break;
    case 34:
    case 50:
      blocks = {3, 4, 6, 3};
      break;
    case 101:
      blocks = {3, 4, 23, 3};
      break;
    default:
      throw std::invalid_argument(internal::Concat("ResNet depth: expected 18, 34, 50 or 101, got ", options.depth));
  }
  GRASPKIT_CHECK_ARG(options.width > 0 && std::isfinite(options.width), "ResNet width: expected > 0, got ",
                     options.width);
  GRASPKIT_CHECK_ARG(options.num_classes >= 0, "ResNet num_classes: expected ≥ 0, got ", options.num_classes);
  const bool bottleneck = options.depth >= 50;
  const int64_t expansion = bottleneck ? BottleneckImpl::kExpansion : BasicBlockImpl::kExpansion;
  const int64_t stem = ScaledChannels(64, options.width);
  stem_conv_ = register_module("stem_conv", Conv(3, stem, 7, 2));
  stem_bn_ = register_module("stem_bn", nn::BatchNorm2d(stem));
  int64_t in = stem;
  auto make_layer = [&](int64_t base, int count, int64_t stride) {
    const int64_t channels = ScaledChannels(base, options.width);
    nn::Sequential layer;
    for (int i = 0; i < count; ++i) {
      if (bottleneck) {
        layer->push_back(Bottleneck(in, channels, i == 0 ? stride : 1));
      } else {
        layer->push_back(BasicBlock(in, channels, i == 0 ? stride : 1));
      }
      in = channels * expansion;
    }
    out_channels_.push_back(in);
    return layer;
  };
  layer1_ = register_module("layer1", make_layer(64, blocks[0], 1));
  layer2_ = register_module("layer2", make_layer(128, blocks[1], 2));
  layer3_ = register_module("layer3", make_layer(256, blocks[2], 2));
  layer4_ = register_module("layer4", make_layer(512, blocks[3], 2));
  if (options.num_classes > 0) fc_ = register_module("fc", nn::Linear(in, options.num_classes));
  InitWeights(*this);
  // Zero-γ on each block's last BN: every residual block starts as the identity, which helps
  // training from scratch (Goyal et al. 2017).
  for (auto& m : modules(false)) {
    if (auto* b = m->as<BasicBlockImpl>()) b->ZeroInitResidual();
    if (auto* b = m->as<BottleneckImpl>()) b->ZeroInitResidual();
  }
}

std::vector<torch::Tensor> ResNetImpl::forward(const torch::Tensor& x) {
  torch::Tensor y = torch::relu(stem_bn_(stem_conv_(x)));
  y = F::max_pool2d(y, F::MaxPool2dFuncOptions(3).stride(2).padding(1));
  const torch::Tensor c2 = layer1_->forward(y);
  const torch::Tensor c3 = layer2_->forward(c2);
  const torch::Tensor c4 = layer3_->forward(c3);
  const torch::Tensor c5 = layer4_->forward(c4);
  return {c2, c3, c4, c5};
}

torch::Tensor ResNetImpl::Classify(const torch::Tensor& x) {
  if (!fc_) throw std::logic_error("ResNet::Classify: built without a classifier (num_classes = 0)");
  const torch::Tensor c5 = forward(x).back();
  return fc_(F::adaptive_avg_pool2d(c5, F::AdaptiveAvgPool2dFuncOptions(1)).flatten(1));
}

// ---------------------------------------------------------------- attention

CosineNonLocalImpl::CosineNonLocalImpl(int64_t channels, int64_t inner_channels) {
  theta_ = register_module("theta", Conv(channels, inner_channels, 1, 1, true));
  phi_ = register_module("phi", Conv(channels, inner_channels, 1, 1, true));
  g_ = register_module("g", Conv(channels, inner_channels, 1, 1, true));
  out_ = register_module("out", Conv(inner_channels, channels, 1));
  out_bn_ = register_module("out_bn", nn::BatchNorm2d(channels));
  ZeroInitOutput();
}

void CosineNonLocalImpl::ZeroInitOutput() {
  torch::NoGradGuard no_grad;
  out_bn_->weight.zero_();
}

torch::Tensor CosineNonLocalImpl::forward(const torch::Tensor& x) {
  const int64_t n = x.size(0), h = x.size(2), w = x.size(3);
  const auto unit = F::NormalizeFuncOptions().dim(1).eps(1e-6);
  const torch::Tensor theta = F::normalize(theta_(x).flatten(2), unit);  // N×C'×HW, unit columns
  const torch::Tensor phi = F::normalize(phi_(x).flatten(2), unit);
  const torch::Tensor g = g_(x).flatten(2);
  const torch::Tensor f = torch::bmm(theta.transpose(1, 2), phi);  // N×HW×HW cosines
  const torch::Tensor y = torch::bmm(g, f.transpose(1, 2)) / static_cast<double>(h * w);  // N×C'×HW
  return x + out_bn_(out_(y.view({n, -1, h, w})));
}

// ---------------------------------------------------------------- pyramid

const std::vector<int>& FeaturePyramidImpl::Strides() {
  static const std::vector<int> strides{4, 8, 16, 32};
  return strides;
}

FeaturePyramidImpl::FeaturePyramidImpl(const PyramidOptions& options) : options_(options) {
  GRASPKIT_CHECK_ARG(options.in_channels.size() == 4, "FeaturePyramid: expected 4 input channel counts (C2..C5), got ",
                     options.in_channels.size());
  GRASPKIT_CHECK_ARG(options.channels >= 1, "FeaturePyramid: channels must be ≥ 1, got ", options.channels);
  const int64_t c = options.channels;
  lateral_ = register_module("lateral", nn::ModuleList());
  output_ = register_module("output", nn::ModuleList());
  for (int64_t in : options.in_channels) {
    lateral_->push_back(ConvBn(in, c, 1, 1, false));
    output_->push_back(ConvBn(c, c, 3, 1, false));
  }
  if (options.kind == PyramidKind::kAfpn) {
    down_ = register_module("down", nn::ModuleList());
    fuse_ = register_module("fuse", nn::ModuleList());
    for (int i = 0; i < 3; ++i) {
      down_->push_back(ConvBn(c, c, 3, 2, true));
      fuse_->push_back(ConvBn(c, c, 3, 1, true));
    }
    attention_ = register_module("attention", CosineNonLocal(c, options.attention_channels));
  }
  InitWeights(*this);
  if (attention_) attention_->ZeroInitOutput();
}

std::vector<torch::Tensor> FeaturePyramidImpl::forward(const std::vector<torch::Tensor>& c) {
  GRASPKIT_CHECK_ARG(c.size() == 4, "FeaturePyramid: expected 4 maps (C2..C5), got ", c.size());
  std::vector<torch::Tensor> p(4);
  for (int i = 0; i < 4; ++i) p[i] = lateral_[i]->as<nn::Sequential>()->forward(c[i]);
  for (int i = 2; i >= 0; --i) {
    p[i] = p[i] + F::interpolate(p[i + 1], F::InterpolateFuncOptions()
                                               .size(std::vector<int64_t>{p[i].size(2), p[i].size(3)})
                                               .mode(torch::kNearest));
  }
  for (int i = 0; i < 4; ++i) p[i] = output_[i]->as<nn::Sequential>()->forward(p[i]);
  if (options_.kind == PyramidKind::kFpn) return p;

  // Bottom-up path (PANet).
  std::vector<torch::Tensor> b(4);
  b[0] = p[0];
  for (int i = 1; i < 4; ++i) {
    const torch::Tensor down = ResizeTo(down_[i - 1]->as<nn::Sequential>()->forward(b[i - 1]), p[i].sizes().slice(2));
    b[i] = fuse_[i - 1]->as<nn::Sequential>()->forward(p[i] + down);
  }
  // Attention A: integrate at the stride-16 level, refine, redistribute.
  const auto mid = b[2].sizes().slice(2);
  torch::Tensor integrated = torch::zeros_like(b[2]);
  for (int i = 0; i < 4; ++i) integrated = integrated + ResizeTo(b[i], mid);
  const torch::Tensor refined = attention_(integrated / 4.0);
  for (int i = 0; i < 4; ++i) b[i] = b[i] + ResizeTo(refined, b[i].sizes().slice(2));
  return b;
}

}  // namespace graspkit::nets
