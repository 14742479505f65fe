#pragma once
/// @file
/// The convolution every graspkit network uses: torch::nn::Conv2d (same parameters, same names in
/// checkpoints) whose inference forward on a single CPU image calls oneDNN directly.
///
/// Why: LibTorch routes a batch-1 convolution on a small map (≤ 20480 input values, kernel ≤ 3)
/// to its im2col + BLAS path, and Debian's LibTorch links the reference BLAS: on the CPU detector
/// those convolutions took 72 of the 106 ms of one detection (docs/detector.md). Training
/// (batch > 1, gradients) and other devices take the ordinary path.

#include <cstdint>

#include <torch/nn/modules/conv.h>
#include <torch/nn/pimpl.h>

namespace graspkit::nets {

class FastConv2dImpl : public torch::nn::Conv2dImpl {
 public:
  /// A `kernel`×`kernel` convolution with zero padding `padding` on each side.
  FastConv2dImpl(int64_t in_channels, int64_t out_channels, int64_t kernel, int64_t stride = 1, int64_t padding = 0,
                 bool bias = true);
  torch::Tensor forward(const torch::Tensor& x);

 private:
  int64_t stride_, padding_;
};
TORCH_MODULE(FastConv2d);

}  // namespace graspkit::nets
