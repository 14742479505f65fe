// Tensor operations of the detector: image → tensor, box ops and NMS, RoIAlign.
// (One translation unit for image_tensor.h, box_ops.h and roi_align.h: LibTorch headers are slow
// to compile, so the torch sources are few and grouped by layer.)
#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/imgproc.hpp>
#include <torch/torch.h>

#include "graspkit/core/error.h"
#include "nets/box_ops.h"
#include "nets/image_tensor.h"
#include "nets/roi_align.h"

namespace graspkit::nets {

namespace F = torch::nn::functional;

// ---------------------------------------------------------------- image → tensor

torch::Tensor BgrImageToTensor(const cv::Mat& bgr, const PixelNormalization& norm) {
  GRASPKIT_CHECK_ARG(!bgr.empty(), "BgrImageToTensor: expected a non-empty image");
  GRASPKIT_CHECK_ARG(bgr.type() == CV_8UC3, "BgrImageToTensor: expected an 8-bit 3-channel BGR image (CV_8UC3), got type ",
                     bgr.type(), " with ", bgr.channels(), " channel(s)");
  for (double s : norm.std) GRASPKIT_CHECK_ARG(s > 0, "BgrImageToTensor: std must be > 0, got ", s);
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);  // a new, continuous buffer
  // from_blob only views `rgb`; .to(kFloat32) copies, so the result owns its memory.
  torch::Tensor t = torch::from_blob(rgb.data, {rgb.rows, rgb.cols, 3}, torch::kUInt8)
                        .to(torch::kFloat32)
                        .permute({2, 0, 1})
                        .contiguous();
  const torch::Tensor mean = torch::tensor({norm.mean[0], norm.mean[1], norm.mean[2]}, torch::kFloat32);
  const torch::Tensor std = torch::tensor({norm.std[0], norm.std[1], norm.std[2]}, torch::kFloat32);
  t.div_(255.0).sub_(mean.view({3, 1, 1})).div_(std.view({3, 1, 1}));
  return t;
}

// ---------------------------------------------------------------- boxes

torch::Tensor PairedBoxIou(const torch::Tensor& a, const torch::Tensor& b) {
  GRASPKIT_CHECK_ARG(a.dim() == 2 && a.size(1) == 4 && a.sizes() == b.sizes(),
                     "PairedBoxIou: expected two N×4 boxes of one size, got ", a.sizes(), " and ", b.sizes());
  const torch::Tensor lt = torch::max(a.narrow(1, 0, 2), b.narrow(1, 0, 2));
  const torch::Tensor rb = torch::min(a.narrow(1, 2, 2), b.narrow(1, 2, 2));
  const torch::Tensor wh = (rb - lt).clamp_min(0);
  const torch::Tensor inter = wh.select(1, 0) * wh.select(1, 1);
  const auto area = [](const torch::Tensor& x) {
    return (x.select(1, 2) - x.select(1, 0)).clamp_min(0) * (x.select(1, 3) - x.select(1, 1)).clamp_min(0);
  };
  return inter / (area(a) + area(b) - inter).clamp_min(1e-6);
}

torch::Tensor BoxIou(const torch::Tensor& a, const torch::Tensor& b) {
  GRASPKIT_CHECK_ARG(a.dim() == 2 && a.size(1) == 4 && b.dim() == 2 && b.size(1) == 4,
                     "BoxIou: expected N×4 and M×4 boxes, got ", a.sizes(), " and ", b.sizes());
  const torch::Tensor area_a = (a.select(1, 2) - a.select(1, 0)).clamp_min(0) * (a.select(1, 3) - a.select(1, 1)).clamp_min(0);
  const torch::Tensor area_b = (b.select(1, 2) - b.select(1, 0)).clamp_min(0) * (b.select(1, 3) - b.select(1, 1)).clamp_min(0);
  const torch::Tensor lt = torch::max(a.unsqueeze(1).narrow(2, 0, 2), b.unsqueeze(0).narrow(2, 0, 2));
  const torch::Tensor rb = torch::min(a.unsqueeze(1).narrow(2, 2, 2), b.unsqueeze(0).narrow(2, 2, 2));
  const torch::Tensor wh = (rb - lt).clamp_min(0);
  const torch::Tensor inter = wh.select(2, 0) * wh.select(2, 1);
  const torch::Tensor uni = area_a.unsqueeze(1) + area_b.unsqueeze(0) - inter;
  return torch::where(uni > 0, inter / uni.clamp_min(1e-12), torch::zeros_like(inter));
}

torch::Tensor EncodeBoxes(const torch::Tensor& reference, const torch::Tensor& target,
                          const BoxCoderWeights& weights) {
  GRASPKIT_CHECK_ARG(reference.sizes() == target.sizes() && reference.dim() == 2 && reference.size(1) == 4,
                     "EncodeBoxes: expected two K×4 tensors, got ", reference.sizes(), " and ", target.sizes());
  const torch::Tensor rw = (reference.select(1, 2) - reference.select(1, 0)).clamp_min(1e-6);
  const torch::Tensor rh = (reference.select(1, 3) - reference.select(1, 1)).clamp_min(1e-6);
  const torch::Tensor rx = reference.select(1, 0) + 0.5 * rw;
  const torch::Tensor ry = reference.select(1, 1) + 0.5 * rh;
  const torch::Tensor tw = (target.select(1, 2) - target.select(1, 0)).clamp_min(1e-6);
  const torch::Tensor th = (target.select(1, 3) - target.select(1, 1)).clamp_min(1e-6);
  const torch::Tensor tx = target.select(1, 0) + 0.5 * tw;
  const torch::Tensor ty = target.select(1, 1) + 0.5 * th;
  return torch::stack({weights[0] * (tx - rx) / rw, weights[1] * (ty - ry) / rh, weights[2] * torch::log(tw / rw),
                       weights[3] * torch::log(th / rh)},
                      1);
}

torch::Tensor DecodeBoxes(const torch::Tensor& reference, const torch::Tensor& deltas,
                          const BoxCoderWeights& weights) {
  GRASPKIT_CHECK_ARG(reference.dim() == 2 && reference.size(1) == 4 && deltas.sizes() == reference.sizes(),
                     "DecodeBoxes: expected two K×4 tensors, got ", reference.sizes(), " and ", deltas.sizes());
  const torch::Tensor rw = reference.select(1, 2) - reference.select(1, 0);
  const torch::Tensor rh = reference.select(1, 3) - reference.select(1, 1);
  const torch::Tensor rx = reference.select(1, 0) + 0.5 * rw;
  const torch::Tensor ry = reference.select(1, 1) + 0.5 * rh;
  const torch::Tensor x = deltas.select(1, 0) / weights[0] * rw + rx;
  const torch::Tensor y = deltas.select(1, 1) / weights[1] * rh + ry;
  const torch::Tensor w = torch::exp((deltas.select(1, 2) / weights[2]).clamp_max(kDecodeMaxLogScale)) * rw;
  const torch::Tensor h = torch::exp((deltas.select(1, 3) / weights[3]).clamp_max(kDecodeMaxLogScale)) * rh;
  return torch::stack({x - 0.5 * w, y - 0.5 * h, x + 0.5 * w, y + 0.5 * h}, 1);
}

torch::Tensor ClipBoxes(const torch::Tensor& boxes, double width, double height) {
  return torch::stack({boxes.select(1, 0).clamp(0, width), boxes.select(1, 1).clamp(0, height),
                       boxes.select(1, 2).clamp(0, width), boxes.select(1, 3).clamp(0, height)},
                      1);
}

torch::Tensor Nms(const torch::Tensor& boxes, const torch::Tensor& scores, double iou_threshold, int64_t max_keep) {
  GRASPKIT_CHECK_ARG(boxes.dim() == 2 && boxes.size(1) == 4, "Nms: expected K×4 boxes, got ", boxes.sizes());
  GRASPKIT_CHECK_ARG(scores.dim() == 1 && scores.size(0) == boxes.size(0), "Nms: expected ", boxes.size(0),
                     " scores, got ", scores.sizes());
  const int64_t n = boxes.size(0);
  if (n == 0 || max_keep == 0) return torch::empty({0}, torch::TensorOptions().dtype(torch::kInt64).device(boxes.device()));
  const torch::Tensor order = std::get<1>(scores.detach().to(torch::kCPU).sort(/*stable=*/true, 0, /*descending=*/true));
  const torch::Tensor sorted = boxes.detach().to(torch::kCPU, torch::kFloat64).index_select(0, order).contiguous();
  const double* b = sorted.data_ptr<double>();
  const int64_t* ord = order.data_ptr<int64_t>();
  std::vector<double> area(n);
  for (int64_t i = 0; i < n; ++i) {
    area[i] = std::max(0.0, b[4 * i + 2] - b[4 * i]) * std::max(0.0, b[4 * i + 3] - b[4 * i + 1]);
  }
  std::vector<char> removed(n, 0);
  std::vector<int64_t> keep;
  for (int64_t i = 0; i < n; ++i) {
    if (removed[i]) continue;
    keep.push_back(ord[i]);
    if (max_keep > 0 && static_cast<int64_t>(keep.size()) >= max_keep) break;
    const double* bi = b + 4 * i;
    for (int64_t j = i + 1; j < n; ++j) {
      if (removed[j]) continue;
      const double* bj = b + 4 * j;
      const double w = std::min(bi[2], bj[2]) - std::max(bi[0], bj[0]);
      const double h = std::min(bi[3], bj[3]) - std::max(bi[1], bj[1]);
      if (w <= 0 || h <= 0) continue;
      const double inter = w * h;
      const double uni = area[i] + area[j] - inter;
      if (uni > 0 && inter / uni > iou_threshold) removed[j] = 1;
    }
  }
  return torch::tensor(keep, torch::kInt64).to(boxes.device());
}

torch::Tensor BatchedNms(const torch::Tensor& boxes, const torch::Tensor& scores, const torch::Tensor& groups,
                         double iou_threshold, int64_t max_keep) {
  GRASPKIT_CHECK_ARG(groups.dim() == 1 && groups.size(0) == boxes.size(0), "BatchedNms: expected ", boxes.size(0),
                     " group ids, got ", groups.sizes());
  if (boxes.size(0) == 0) return Nms(boxes, scores, iou_threshold, max_keep);
  const torch::Tensor b = boxes.detach().to(torch::kFloat64);
  const double span = b.max().item<double>() - b.min().item<double>() + 1.0;
  const torch::Tensor offset = groups.to(torch::kFloat64) * span;
  return Nms(b + offset.unsqueeze(1), scores, iou_threshold, max_keep);
}

// ---------------------------------------------------------------- RoIAlign

torch::Tensor RoiAlign(const torch::Tensor& features, const torch::Tensor& rois, int output_size,
                       double spatial_scale, int sampling_ratio) {
  GRASPKIT_CHECK_ARG(features.dim() == 4, "RoiAlign: expected N×C×H×W features, got ", features.sizes());
  GRASPKIT_CHECK_ARG(rois.dim() == 2 && rois.size(1) == 5, "RoiAlign: expected K×5 rois, got ", rois.sizes());
  GRASPKIT_CHECK_ARG(output_size >= 1, "RoiAlign: output_size must be ≥ 1, got ", output_size);
  GRASPKIT_CHECK_ARG(sampling_ratio >= 1, "RoiAlign: sampling_ratio must be ≥ 1, got ", sampling_ratio);
  GRASPKIT_CHECK_ARG(spatial_scale > 0, "RoiAlign: spatial_scale must be > 0, got ", spatial_scale);
  const int64_t k = rois.size(0), c = features.size(1), height = features.size(2), width = features.size(3);
  const auto opts = features.options();
  if (k == 0) return torch::zeros({0, c, output_size, output_size}, opts);
  const torch::Tensor r = rois.detach().to(features.device(), features.scalar_type());
  // aligned=True: a pixel's centre sits at its integer index, so shift by half a pixel.
  const torch::Tensor x1 = r.select(1, 1) * spatial_scale - 0.5;
  const torch::Tensor y1 = r.select(1, 2) * spatial_scale - 0.5;
  const torch::Tensor bin_w = (r.select(1, 3) - r.select(1, 1)) * spatial_scale / output_size;
  const torch::Tensor bin_h = (r.select(1, 4) - r.select(1, 2)) * spatial_scale / output_size;
  const int64_t s = static_cast<int64_t>(output_size) * sampling_ratio;
  // Sample q = p·sr + i sits at (p + (i + 0.5)/sr) bins from the RoI's corner.
  const torch::Tensor t = (torch::arange(s, opts) + 0.5) / sampling_ratio;
  const torch::Tensor xs = x1.unsqueeze(1) + t.unsqueeze(0) * bin_w.unsqueeze(1);  // K×S
  const torch::Tensor ys = y1.unsqueeze(1) + t.unsqueeze(0) * bin_h.unsqueeze(1);  // K×S
  // torchvision: samples beyond one pixel outside the map are 0; inside, coordinates clamp to the
  // border, which is grid_sample's "border" padding.
  const torch::Tensor valid = ((ys >= -1.0) & (ys <= height)).unsqueeze(2) & ((xs >= -1.0) & (xs <= width)).unsqueeze(1);
  const torch::Tensor gx = ((2.0 * xs + 1.0) / width - 1.0).unsqueeze(1).expand({k, s, s});
  const torch::Tensor gy = ((2.0 * ys + 1.0) / height - 1.0).unsqueeze(2).expand({k, s, s});
  const torch::Tensor grid = torch::stack({gx, gy}, 3);  // K×S×S×2, (x, y)
  // One grid_sample for the whole batch: image b's RoIs form rows of its grid, padded to the
  // largest count (padding rows are sampled and dropped).
  const torch::Tensor batch = r.select(1, 0).round().to(torch::kInt64);
  const int64_t n = features.size(0);
  GRASPKIT_CHECK_ARG(batch.min().item<int64_t>() >= 0 && batch.max().item<int64_t>() < n,
                     "RoiAlign: roi batch indices must lie in [0, ", n, "), got ", batch.min().item<int64_t>(), "..",
                     batch.max().item<int64_t>());
  const torch::Tensor counts = torch::bincount(batch, {}, n);
  const int64_t kmax = counts.max().item<int64_t>();
  const torch::Tensor order = std::get<1>(batch.sort(/*stable=*/true, 0, false));
  const torch::Tensor sorted_batch = batch.index_select(0, order);
  const torch::Tensor first = torch::cumsum(counts, 0) - counts;  // index of each image's first RoI in `order`
  const torch::Tensor slot = torch::arange(k, batch.options()) - first.index_select(0, sorted_batch);
  const torch::Tensor row = sorted_batch * kmax + slot;  // row in the padded N·kmax layout
  torch::Tensor padded = torch::zeros({n * kmax, s, s, 2}, opts);
  padded = padded.index_copy(0, row, grid.index_select(0, order));
  const auto grid_opts = F::GridSampleFuncOptions().mode(torch::kBilinear).padding_mode(torch::kBorder).align_corners(false);
  const torch::Tensor sampled = F::grid_sample(features, padded.view({n, kmax * s, s, 2}), grid_opts);  // N×C×(kmax·S)×S
  // Gather (image, slot) for each RoI straight from the sampled map: K×C×S×S, input order.
  const torch::Tensor inverse = torch::argsort(order);
  const torch::Tensor image_of = sorted_batch.index_select(0, inverse);
  const torch::Tensor slot_of = slot.index_select(0, inverse);
  torch::Tensor samples =
      sampled.view({n, c, kmax, s, s}).index({image_of, torch::indexing::Slice(), slot_of});  // K×C×S×S
  // Proposals are clipped to the image, so samples outside the map are rare: mask only then.
  if (!valid.all().item<bool>()) samples = samples * valid.unsqueeze(1).to(samples.scalar_type());
  if (sampling_ratio == 1) return samples;
  return F::avg_pool2d(samples, F::AvgPool2dFuncOptions(sampling_ratio).stride(sampling_ratio));
}

torch::Tensor AssignPyramidLevels(const torch::Tensor& rois, const std::vector<int>& strides,
                                  double canonical_size) {
  GRASPKIT_CHECK_ARG(!strides.empty(), "AssignPyramidLevels: expected at least one level");
  GRASPKIT_CHECK_ARG(rois.dim() == 2 && rois.size(1) == 5, "AssignPyramidLevels: expected K×5 rois, got ",
                     rois.sizes());
  const torch::Tensor r = rois.detach();
  const torch::Tensor size = ((r.select(1, 3) - r.select(1, 1)) * (r.select(1, 4) - r.select(1, 2))).clamp_min(1e-6).sqrt();
  // Level index of stride 16 (P4) among `strides` (consecutive powers of two).
  const double canonical_level = std::log2(16.0 / strides.front());
  const torch::Tensor k = torch::floor(canonical_level + torch::log2(size / canonical_size + 1e-6));
  return k.clamp(0, static_cast<double>(strides.size() - 1)).to(torch::kInt64);
}

torch::Tensor MultiLevelRoiAlign(const std::vector<torch::Tensor>& features, const std::vector<int>& strides,
                                 const torch::Tensor& rois, int output_size, int sampling_ratio,
                                 double canonical_size) {
  GRASPKIT_CHECK_ARG(features.size() == strides.size() && !features.empty(),
                     "MultiLevelRoiAlign: expected one stride per feature map, got ", features.size(), " maps and ",
                     strides.size(), " strides");
  const int64_t c = features.front().size(1);
  if (rois.size(0) == 0) return torch::zeros({0, c, output_size, output_size}, features.front().options());
  const torch::Tensor levels = AssignPyramidLevels(rois, strides, canonical_size).to(torch::kCPU);
  std::vector<torch::Tensor> pooled, index;
  for (size_t l = 0; l < features.size(); ++l) {
    const torch::Tensor idx = torch::nonzero(levels == static_cast<int64_t>(l)).flatten().to(rois.device());
    if (idx.numel() == 0) continue;
    pooled.push_back(RoiAlign(features[l], rois.index_select(0, idx), output_size, 1.0 / strides[l], sampling_ratio));
    index.push_back(idx);
  }
  // Every RoI has exactly one level: invert the concatenated order.
  return torch::cat(pooled).index_select(0, torch::argsort(torch::cat(index)).to(features.front().device()));
}

}  // namespace graspkit::nets
