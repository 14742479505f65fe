#pragma once
/// @file
/// The feature pyramids of paper §2.2 (SPEC §3): FPN and AFPN.
///
/// - FPN (Lin et al. 2017): lateral 1×1 convolutions on C2..C5 and the top-down path with nearest
///   upsampling, then a 3×3 convolution per level → P2..P5 (strides 4..32).
/// - AFPN: FPN, then a bottom-up path as in PANet (Liu et al. 2018): N2 = P2,
///   N(l+1) = conv3×3(P(l+1) + conv3×3_stride2(N(l))), then the attention block A.
///   The paper's Fig. 2 is not in the text we hold; our A follows its stated purpose ("every level
///   shares similar semantics and precise positions"): the levels are brought to the stride-16 size
///   (max-pool down, nearest up) and averaged, refined by a cosine non-local block, and the result
///   is resized back and added to every level (integrate–refine–redistribute).
/// Every convolution is followed by batch normalisation (trained from scratch).

#include <cstdint>
#include <vector>

#include <torch/nn/module.h>
#include <torch/nn/modules/batchnorm.h>
#include <torch/nn/modules/container/modulelist.h>
#include <torch/nn/modules/container/sequential.h>
#include <torch/nn/pimpl.h>

#include "graspkit/nets/model_config.h"

#include "nets/conv.h"

namespace graspkit::nets {

/// Non-local block (Wang et al. 2018) with cosine similarity as the pairwise function:
/// y_i = (1/N) Σ_j cos(θ(x_i), φ(x_j)) g(x_j), z = x + BN(W_z y) (W_z's BN starts at zero, so the
/// block starts as the identity). θ, φ, g, W_z are 1×1 convolutions.
class CosineNonLocalImpl : public torch::nn::Module {
 public:
  CosineNonLocalImpl(int64_t channels, int64_t inner_channels);
  torch::Tensor forward(const torch::Tensor& x);
  /// Sets W_z's BN γ to 0: the block is the identity until it learns otherwise.
  void ZeroInitOutput();

 private:
  FastConv2d theta_{nullptr}, phi_{nullptr}, g_{nullptr}, out_{nullptr};
  torch::nn::BatchNorm2d out_bn_{nullptr};
};
TORCH_MODULE(CosineNonLocal);

/// Options of the pyramid.
struct PyramidOptions {
  PyramidKind kind = PyramidKind::kAfpn;
  std::vector<int64_t> in_channels;  ///< Channels of C2..C5. @pre 4 values.
  int64_t channels = 64;             ///< Channels of every output level.
  int64_t attention_channels = 32;   ///< θ/φ/g channels of the attention block (AFPN).
};

/// FPN or AFPN over C2..C5 → 4 maps of `channels` channels, strides 4, 8, 16, 32.
class FeaturePyramidImpl : public torch::nn::Module {
 public:
  /// @throws std::invalid_argument unless 4 input channel counts are given.
  explicit FeaturePyramidImpl(const PyramidOptions& options);
  std::vector<torch::Tensor> forward(const std::vector<torch::Tensor>& c);
  static const std::vector<int>& Strides();
  const PyramidOptions& options() const { return options_; }

 private:
  PyramidOptions options_;
  torch::nn::ModuleList lateral_{nullptr}, output_{nullptr}, down_{nullptr}, fuse_{nullptr};
  CosineNonLocal attention_{nullptr};
};
TORCH_MODULE(FeaturePyramid);

}  // namespace graspkit::nets
