#pragma once
/// @file
/// The grasp head of Chu et al. (2018) on pooled proposals (SPEC §3): two fully connected layers,
/// then `angle_bins` + 1 classes (18 bins of 10° and background) and a class-agnostic box
/// regression. A grasp is the decoded box (its centre and size) with its bin's centre angle.
///
/// The fully connected layers are written as convolutions (an R×R one, then 1×1 ones): the same
/// maps, but run by oneDNN; Debian's LibTorch sends matrix products to the reference BLAS, which
/// is about 8× slower on this CPU (measured in docs/detector.md).

#include <cstdint>
#include <tuple>
#include <utility>

#include <torch/nn/module.h>
#include <torch/nn/pimpl.h>

#include "nets/conv.h"

namespace graspkit::nets {

class GraspHeadImpl : public torch::nn::Module {
 public:
  /// @param channels C and @param roi_size R of the pooled RoIs (K×C×R×R).
  GraspHeadImpl(int64_t channels, int64_t roi_size, int64_t hidden, int64_t angle_bins);
  /// Pooled RoIs K×C×R×R → class logits K×(bins + 1) and box deltas K×4.
  std::pair<torch::Tensor, torch::Tensor> forward(const torch::Tensor& pooled);

 private:
  FastConv2d fc1_{nullptr}, fc2_{nullptr}, cls_{nullptr}, reg_{nullptr};
};
TORCH_MODULE(GraspHead);

}  // namespace graspkit::nets
