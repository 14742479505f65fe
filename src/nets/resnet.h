#pragma once
/// @file
/// ResNet-18/34/50/101 (He et al. 2016) in the LibTorch C++ frontend, trained from scratch, with a
/// channel-width multiplier. As a detection backbone it returns C2..C5 (strides 4, 8, 16, 32;
/// paper §2.1: "C2..C5 feed the pyramid"); with `num_classes > 0` it also has the classifier
/// (global average pool + fully connected), used as the timing reference of `bench detect`.

#include <cstdint>
#include <vector>

#include <torch/nn/module.h>
#include <torch/nn/modules/batchnorm.h>
#include <torch/nn/modules/container/sequential.h>
#include <torch/nn/modules/linear.h>
#include <torch/nn/pimpl.h>

#include "nets/conv.h"

namespace graspkit::nets {

/// Options of a ResNet.
struct ResNetOptions {
  int depth = 18;       ///< @pre 18, 34, 50 or 101.
  double width = 1.0;   ///< Multiplier on 64/128/256/512 channels, rounded to a multiple of 8. @pre > 0.
  int num_classes = 0;  ///< 0: backbone only (no classifier).
};

/// `base` channels × `width`, rounded to a multiple of 8 (at least 8).
int64_t ScaledChannels(int64_t base, double width);

/// Two 3×3 convolutions with a residual connection (ResNet-18/34).
class BasicBlockImpl : public torch::nn::Module {
 public:
  static constexpr int64_t kExpansion = 1;
  BasicBlockImpl(int64_t in_channels, int64_t channels, int64_t stride);
  torch::Tensor forward(const torch::Tensor& x);
  /// Sets the last BN's γ to 0, so the block starts as the identity (Goyal et al. 2017).
  void ZeroInitResidual();

 private:
  FastConv2d conv1_{nullptr}, conv2_{nullptr};
  torch::nn::BatchNorm2d bn1_{nullptr}, bn2_{nullptr};
  torch::nn::Sequential downsample_{nullptr};
};
TORCH_MODULE(BasicBlock);

/// 1×1 → 3×3 (stride) → 1×1 ×4 with a residual connection (ResNet-50/101).
class BottleneckImpl : public torch::nn::Module {
 public:
  static constexpr int64_t kExpansion = 4;
  BottleneckImpl(int64_t in_channels, int64_t channels, int64_t stride);
  torch::Tensor forward(const torch::Tensor& x);
  /// Sets the last BN's γ to 0, so the block starts as the identity (Goyal et al. 2017).
  void ZeroInitResidual();

 private:
  FastConv2d conv1_{nullptr}, conv2_{nullptr}, conv3_{nullptr};
  torch::nn::BatchNorm2d bn1_{nullptr}, bn2_{nullptr}, bn3_{nullptr};
  torch::nn::Sequential downsample_{nullptr};
};
TORCH_MODULE(Bottleneck);

/// The ResNet. Input N×3×H×W (normalised RGB).
class ResNetImpl : public torch::nn::Module {
 public:
  /// @throws std::invalid_argument for an unsupported depth or a width ≤ 0.
  explicit ResNetImpl(const ResNetOptions& options);

  /// C2, C3, C4, C5: N×out_channels()[i]×ceil(H/s)×ceil(W/s) for s = 4, 8, 16, 32.
  std::vector<torch::Tensor> forward(const torch::Tensor& x);

  /// Class logits N×num_classes. @throws std::logic_error when built without a classifier.
  torch::Tensor Classify(const torch::Tensor& x);

  /// Channels of C2..C5.
  const std::vector<int64_t>& out_channels() const { return out_channels_; }
  const ResNetOptions& options() const { return options_; }

 private:
  ResNetOptions options_;
  std::vector<int64_t> out_channels_;
  FastConv2d stem_conv_{nullptr};
  torch::nn::BatchNorm2d stem_bn_{nullptr};
  torch::nn::Sequential layer1_{nullptr}, layer2_{nullptr}, layer3_{nullptr}, layer4_{nullptr};
  torch::nn::Linear fc_{nullptr};
};
TORCH_MODULE(ResNet);

}  // namespace graspkit::nets
