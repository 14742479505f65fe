#pragma once
/// @file
/// Axis-aligned box operations of Faster R-CNN (Ren et al. 2015), on tensors of boxes
/// (x1, y1, x2, y2) in pixels: IoU, the delta encoding of eq 2, clipping, and greedy NMS
/// (written here: torchvision's C++ ops are not packaged).
///
/// Grasps enter as boxes the way Chu et al. (2018) do it: the unrotated rectangle
/// (x ± w/2, y ± h/2) with the angle as a class label.

#include <array>
#include <cmath>

#include <torch/types.h>

namespace graspkit::nets {

/// Weights (wx, wy, ww, wh) of the delta encoding; Faster R-CNN's head uses (10, 10, 5, 5).
using BoxCoderWeights = std::array<double, 4>;

/// IoU of every box in `a` (N×4) with every box in `b` (M×4) → N×M. Empty boxes give 0.
torch::Tensor BoxIou(const torch::Tensor& a, const torch::Tensor& b);
/// IoU of row i of `a` with row i of `b` (both N×4, x1 y1 x2 y2): N.
torch::Tensor PairedBoxIou(const torch::Tensor& a, const torch::Tensor& b);

/// Deltas (dx, dy, dw, dh) that move `reference` boxes onto `target` boxes (both K×4):
/// dx = wx·(x_t − x_r)/w_r, dw = ww·log(w_t/w_r), and likewise for y, h (Ren et al. eq 2).
torch::Tensor EncodeBoxes(const torch::Tensor& reference, const torch::Tensor& target,
                          const BoxCoderWeights& weights);

/// DecodeBoxes' cap on the unweighted dw, dh (Detectron's log(1000/16)): a box grows at most 62.5×.
inline const double kDecodeMaxLogScale = std::log(1000.0 / 16.0);

/// The inverse of EncodeBoxes; dw, dh (divided by their weights) are clamped at kDecodeMaxLogScale.
torch::Tensor DecodeBoxes(const torch::Tensor& reference, const torch::Tensor& deltas,
                          const BoxCoderWeights& weights);

/// Boxes clipped to [0, width] × [0, height].
torch::Tensor ClipBoxes(const torch::Tensor& boxes, double width, double height);

/// Greedy non-maximum suppression: the indices (into `boxes`, int64) of the kept boxes by
/// decreasing score; a box is dropped when its IoU with a kept, higher-scoring box exceeds
/// `iou_threshold`. Ties keep the lower index first. Stops once `max_keep` boxes are kept
/// (all when < 0). The result is on the device of `boxes`.
/// @throws std::invalid_argument when the shapes disagree (K×4 boxes, K scores).
torch::Tensor Nms(const torch::Tensor& boxes, const torch::Tensor& scores, double iou_threshold,
                  int64_t max_keep = -1);

/// NMS applied independently within each value of `groups` (K, int64), as one call (boxes of
/// different groups are moved apart so that they never overlap).
torch::Tensor BatchedNms(const torch::Tensor& boxes, const torch::Tensor& scores, const torch::Tensor& groups,
                         double iou_threshold, int64_t max_keep = -1);

}  // namespace graspkit::nets
