// Image → tensor, box ops, NMS and RoIAlign against direct references.
#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "nets/box_ops.h"
#include "nets/image_tensor.h"
#include "nets/roi_align.h"

namespace graspkit::nets {
namespace {

// ---------------------------------------------------------------- image → tensor

TEST(BgrImageToTensor, ConvertsOrderScaleAndNormalisation) {
  cv::Mat bgr(2, 3, CV_8UC3, cv::Scalar(0, 0, 0));
  bgr.at<cv::Vec3b>(1, 2) = cv::Vec3b(10, 20, 255);  // B, G, R
  PixelNormalization norm;
  norm.mean = {0.5, 0.25, 0.0};
  norm.std = {0.5, 1.0, 2.0};
  torch::Tensor t = BgrImageToTensor(bgr, norm);
  bgr.release();  // the tensor owns its memory
  ASSERT_EQ(t.sizes(), (std::vector<int64_t>{3, 2, 3}));
  EXPECT_EQ(t.dtype(), torch::kFloat32);
  EXPECT_TRUE(t.is_contiguous());
  EXPECT_NEAR(t[0][1][2].item<double>(), (255 / 255.0 - 0.5) / 0.5, 1e-6);  // R first
  EXPECT_NEAR(t[1][1][2].item<double>(), (20 / 255.0 - 0.25) / 1.0, 1e-6);
  EXPECT_NEAR(t[2][1][2].item<double>(), (10 / 255.0 - 0.0) / 2.0, 1e-6);
  EXPECT_NEAR(t[0][0][0].item<double>(), -1.0, 1e-6);
}

TEST(BgrImageToTensor, RejectsBadImages) {
  EXPECT_THROW(BgrImageToTensor(cv::Mat()), std::invalid_argument);
  EXPECT_THROW(BgrImageToTensor(cv::Mat(4, 4, CV_8UC1)), std::invalid_argument);
  EXPECT_THROW(BgrImageToTensor(cv::Mat(4, 4, CV_32FC3)), std::invalid_argument);
  PixelNormalization bad;
  bad.std[1] = 0;
  EXPECT_THROW(BgrImageToTensor(cv::Mat(4, 4, CV_8UC3), bad), std::invalid_argument);
  // A non-continuous view (a ROI) converts like its copy.
  cv::Mat big(10, 10, CV_8UC3);
  cv::randu(big, 0, 255);
  const cv::Mat roi = big(cv::Rect(2, 3, 5, 4));
  EXPECT_TRUE(torch::equal(BgrImageToTensor(roi), BgrImageToTensor(roi.clone())));
}

// ---------------------------------------------------------------- boxes

TEST(BoxOps, IouEncodeDecode) {
  const torch::Tensor a = torch::tensor({0.f, 0.f, 10.f, 10.f, 5.f, 5.f, 15.f, 15.f}).view({2, 4});
  const torch::Tensor b = torch::tensor({0.f, 0.f, 10.f, 10.f, 20.f, 20.f, 21.f, 21.f, 3.f, 3.f, 3.f, 9.f}).view({3, 4});
  const torch::Tensor iou = BoxIou(a, b);
  ASSERT_EQ(iou.sizes(), (std::vector<int64_t>{2, 3}));
  EXPECT_NEAR(iou[0][0].item<double>(), 1.0, 1e-6);
  EXPECT_NEAR(iou[1][0].item<double>(), 25.0 / 175.0, 1e-6);
  EXPECT_NEAR(iou[0][1].item<double>(), 0.0, 1e-6);
  EXPECT_NEAR(iou[0][2].item<double>(), 0.0, 1e-6);  // empty box
  torch::manual_seed(3);
  const torch::Tensor ref = torch::rand({20, 2}) * 100;
  const torch::Tensor r = torch::cat({ref, ref + 1 + torch::rand({20, 2}) * 50}, 1);
  const torch::Tensor t0 = torch::rand({20, 2}) * 100;
  const torch::Tensor t = torch::cat({t0, t0 + 1 + torch::rand({20, 2}) * 50}, 1);
  const BoxCoderWeights w{10, 10, 5, 5};
  EXPECT_TRUE(torch::allclose(DecodeBoxes(r, EncodeBoxes(r, t, w), w), t, 1e-4, 1e-3));
  const torch::Tensor clipped = ClipBoxes(torch::tensor({-5.f, 3.f, 50.f, 70.f}).view({1, 4}), 40, 60);
  EXPECT_TRUE(torch::equal(clipped, torch::tensor({0.f, 3.f, 40.f, 60.f}).view({1, 4})));
}

// ---------------------------------------------------------------- NMS

// Direct greedy NMS: visit by decreasing score (lower index first on ties), keep a box unless it
// overlaps a kept one by more than the threshold.
std::vector<int64_t> ReferenceNms(const std::vector<std::array<double, 4>>& boxes, const std::vector<double>& scores,
                                  double threshold) {
  std::vector<int64_t> order(boxes.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int64_t a, int64_t b) { return scores[a] > scores[b]; });
  auto iou = [&](int64_t i, int64_t j) {
    const auto& a = boxes[i];
    const auto& b = boxes[j];
    const double w = std::max(0.0, std::min(a[2], b[2]) - std::max(a[0], b[0]));
    const double h = std::max(0.0, std::min(a[3], b[3]) - std::max(a[1], b[1]));
    const double u = (a[2] - a[0]) * (a[3] - a[1]) + (b[2] - b[0]) * (b[3] - b[1]) - w * h;
    return u > 0 ? w * h / u : 0.0;
  };
  std::vector<int64_t> keep;
  for (int64_t i : order) {
    bool ok = true;
    for (int64_t k : keep) ok = ok && iou(i, k) <= threshold;
    if (ok) keep.push_back(i);
  }
  return keep;
}

std::vector<int64_t> ToVector(const torch::Tensor& t) {
  const torch::Tensor c = t.to(torch::kCPU, torch::kInt64).contiguous();
  return std::vector<int64_t>(c.data_ptr<int64_t>(), c.data_ptr<int64_t>() + c.numel());
}

TEST(Nms, HandExample) {
  // A and D coincide, B overlaps them by 0.68, C is apart.
  const torch::Tensor boxes =
      torch::tensor({0.f, 0.f, 10.f, 10.f, 1.f, 1.f, 11.f, 11.f, 20.f, 20.f, 30.f, 30.f, 0.f, 0.f, 10.f, 10.f}).view({4, 4});
  const torch::Tensor scores = torch::tensor({0.9f, 0.8f, 0.7f, 0.95f});
  EXPECT_EQ(ToVector(Nms(boxes, scores, 0.5)), (std::vector<int64_t>{3, 2}));
  EXPECT_EQ(ToVector(Nms(boxes, scores, 0.7)), (std::vector<int64_t>{3, 1, 2}));
  EXPECT_EQ(ToVector(Nms(boxes, scores, 0.7, 2)), (std::vector<int64_t>{3, 1}));
  // Ties: the lower index first.
  EXPECT_EQ(ToVector(Nms(boxes, torch::ones({4}), 0.5)), (std::vector<int64_t>{0, 2}));
  EXPECT_EQ(Nms(torch::zeros({0, 4}), torch::zeros({0}), 0.5).numel(), 0);
  EXPECT_THROW(Nms(boxes, torch::ones({3}), 0.5), std::invalid_argument);
  // Groups never suppress each other.
  EXPECT_EQ(ToVector(BatchedNms(boxes, scores, torch::tensor({0, 1, 0, 0}, torch::kInt64), 0.5)),
            (std::vector<int64_t>{3, 1, 2}));
}

TEST(Nms, MatchesTheDirectReferenceOnRandomBoxes) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  for (int trial = 0; trial < 20; ++trial) {
    const int n = 1 + static_cast<int>(u(rng) * 200);
    std::vector<std::array<double, 4>> boxes;
    std::vector<double> scores;
    std::vector<float> flat;
    for (int i = 0; i < n; ++i) {
      const double x = u(rng) * 100, y = u(rng) * 100, w = 1 + u(rng) * 30, h = 1 + u(rng) * 30;
      boxes.push_back({x, y, x + w, y + h});
      // Quantised scores make ties common.
      scores.push_back(std::floor(u(rng) * 20) / 20);
      for (double v : boxes.back()) flat.push_back(static_cast<float>(v));
    }
    // Compare in float precision, as the tensor holds them.
    for (auto& b : boxes) {
      for (double& v : b) v = static_cast<float>(v);
    }
    const double threshold = 0.1 + 0.8 * u(rng);
    const torch::Tensor tb = torch::tensor(flat).view({n, 4});
    const torch::Tensor ts = torch::tensor(std::vector<float>(scores.begin(), scores.end()));
    EXPECT_EQ(ToVector(Nms(tb, ts, threshold)), ReferenceNms(boxes, scores, threshold)) << "trial " << trial;
  }
}

// ---------------------------------------------------------------- RoIAlign

// torchvision's bilinear_interpolate (roi_align_kernel.cpp), written out.
double Bilinear(const torch::TensorAccessor<double, 2>& f, int height, int width, double y, double x) {
  if (y < -1.0 || y > height || x < -1.0 || x > width) return 0.0;
  if (y <= 0) y = 0;
  if (x <= 0) x = 0;
  int y_low = static_cast<int>(y), x_low = static_cast<int>(x), y_high, x_high;
  if (y_low >= height - 1) {
    y_high = y_low = height - 1;
    y = y_low;
  } else {
    y_high = y_low + 1;
  }
  if (x_low >= width - 1) {
    x_high = x_low = width - 1;
    x = x_low;
  } else {
    x_high = x_low + 1;
  }
  const double ly = y - y_low, lx = x - x_low, hy = 1 - ly, hx = 1 - lx;
  return hy * hx * f[y_low][x_low] + hy * lx * f[y_low][x_high] + ly * hx * f[y_high][x_low] +
         ly * lx * f[y_high][x_high];
}

// torchvision roi_align(aligned=True, sampling_ratio=sr), written out loop by loop.
torch::Tensor ReferenceRoiAlign(const torch::Tensor& features, const torch::Tensor& rois, int out, double scale, int sr) {
  const torch::Tensor f = features.to(torch::kFloat64);
  const torch::Tensor r = rois.to(torch::kFloat64);
  const int64_t k = r.size(0), c = f.size(1);
  const int height = static_cast<int>(f.size(2)), width = static_cast<int>(f.size(3));
  torch::Tensor result = torch::zeros({k, c, out, out}, torch::kFloat64);
  auto ra = r.accessor<double, 2>();
  auto oa = result.accessor<double, 4>();
  for (int64_t i = 0; i < k; ++i) {
    const int64_t b = static_cast<int64_t>(ra[i][0]);
    const double x0 = ra[i][1] * scale - 0.5, y0 = ra[i][2] * scale - 0.5;
    const double bw = (ra[i][3] - ra[i][1]) * scale / out, bh = (ra[i][4] - ra[i][2]) * scale / out;
    for (int64_t ch = 0; ch < c; ++ch) {
      const torch::Tensor plane = f[b][ch].contiguous();
      auto fa = plane.accessor<double, 2>();
      for (int ph = 0; ph < out; ++ph) {
        for (int pw = 0; pw < out; ++pw) {
          double sum = 0;
          for (int iy = 0; iy < sr; ++iy) {
            for (int ix = 0; ix < sr; ++ix) {
              const double y = y0 + ph * bh + (iy + 0.5) * bh / sr;
              const double x = x0 + pw * bw + (ix + 0.5) * bw / sr;
              sum += Bilinear(fa, height, width, y, x);
            }
          }
          oa[i][ch][ph][pw] = sum / (sr * sr);
        }
      }
    }
  }
  return result;
}

TEST(RoiAlign, MatchesTheDirectReference) {
  torch::manual_seed(11);
  const torch::Tensor features = torch::randn({2, 3, 9, 11});
  // Inside, straddling the border, beyond it, tiny, and one in the second image.
  const torch::Tensor rois = torch::tensor({0.f, 2.f, 3.f, 15.f, 12.f,    //
                                            1.f, -6.f, -4.f, 8.f, 6.f,    //
                                            0.f, 14.f, 10.f, 30.f, 24.f,  //
                                            1.f, 5.3f, 7.1f, 5.9f, 7.4f,  //
                                            1.f, 0.f, 0.f, 22.f, 18.f,    //
                                            0.f, 18.f, 13.f, 40.f, 30.f})
                                 .view({6, 5});
  for (int sr : {1, 2, 3}) {
    for (int out : {1, 2, 7}) {
      const torch::Tensor got = RoiAlign(features, rois, out, 0.5, sr);
      const torch::Tensor want = ReferenceRoiAlign(features, rois, out, 0.5, sr);
      ASSERT_EQ(got.sizes(), want.sizes());
      EXPECT_TRUE(torch::allclose(got.to(torch::kFloat64), want, 1e-4, 1e-5))
          << "sr " << sr << " out " << out << " max diff " << (got.to(torch::kFloat64) - want).abs().max().item<double>();
    }
  }
}

TEST(RoiAlign, LinearFeaturesGiveBinCentreValues) {
  // f(x, y) = 2x + 3y + 1 on feature pixels: bilinear sampling is exact, so each bin's mean is f at
  // the bin centre.
  const int h = 12, w = 16;
  const torch::Tensor xs = torch::arange(w, torch::kFloat64).view({1, w}).expand({h, w});
  const torch::Tensor ys = torch::arange(h, torch::kFloat64).view({h, 1}).expand({h, w});
  const torch::Tensor f = (2 * xs + 3 * ys + 1).view({1, 1, h, w}).to(torch::kFloat32);
  const torch::Tensor roi = torch::tensor({0.f, 4.f, 6.f, 20.f, 14.f}).view({1, 5});  // input px, stride 2
  const torch::Tensor got = RoiAlign(f, roi, 4, 0.5, 2);
  for (int ph = 0; ph < 4; ++ph) {
    for (int pw = 0; pw < 4; ++pw) {
      const double x = 4 * 0.5 - 0.5 + (pw + 0.5) * (16 * 0.5 / 4);
      const double y = 6 * 0.5 - 0.5 + (ph + 0.5) * (8 * 0.5 / 4);
      EXPECT_NEAR(got[0][0][ph][pw].item<double>(), 2 * x + 3 * y + 1, 1e-4);
    }
  }
}

TEST(RoiAlign, GradientIsTheAdjointOfTheForwardMap) {
  // RoIAlign is linear in the features: d/dF <RoiAlign(F), W> at entry e equals <RoiAlign(e), W>.
  torch::manual_seed(5);
  const torch::Tensor f = torch::randn({1, 2, 6, 7}, torch::kFloat64).requires_grad_(true);
  const torch::Tensor rois = torch::tensor({0.0, 1.0, 2.0, 11.0, 9.0, 0.0, -2.0, 3.0, 6.0, 14.0}, torch::kFloat64).view({2, 5});
  const torch::Tensor weight = torch::randn({2, 2, 3, 3}, torch::kFloat64);
  (RoiAlign(f, rois, 3, 0.5, 2) * weight).sum().backward();
  const torch::Tensor grad = f.grad();
  for (int trial = 0; trial < 12; ++trial) {
    const int64_t c = trial % 2, y = (trial * 5) % 6, x = (trial * 3) % 7;
    torch::Tensor e = torch::zeros({1, 2, 6, 7}, torch::kFloat64);
    e[0][c][y][x] = 1.0;
    const double want = (ReferenceRoiAlign(e, rois, 3, 0.5, 2) * weight).sum().item<double>();
    EXPECT_NEAR(grad[0][c][y][x].item<double>(), want, 1e-9) << c << "," << y << "," << x;
  }
}

TEST(RoiAlign, RejectsBadArguments) {
  const torch::Tensor f = torch::zeros({1, 1, 4, 4});
  EXPECT_THROW(RoiAlign(f, torch::zeros({2, 4}), 2, 1.0, 1), std::invalid_argument);
  EXPECT_THROW(RoiAlign(f.view({1, 4, 4}), torch::zeros({2, 5}), 2, 1.0, 1), std::invalid_argument);
  EXPECT_THROW(RoiAlign(f, torch::zeros({2, 5}), 0, 1.0, 1), std::invalid_argument);
  EXPECT_THROW(RoiAlign(f, torch::tensor({3.f, 0.f, 0.f, 1.f, 1.f}).view({1, 5}), 2, 1.0, 1), std::invalid_argument);
  EXPECT_EQ(RoiAlign(f, torch::zeros({0, 5}), 2, 1.0, 1).sizes(), (std::vector<int64_t>{0, 1, 2, 2}));
}

TEST(MultiLevelRoiAlign, PoolsEachRoiFromItsLevel) {
  const std::vector<int> strides{4, 8, 16, 32};
  const torch::Tensor rois = torch::tensor({0.f, 0.f, 0.f, 16.f, 16.f,     // 16 → P2
                                            0.f, 0.f, 0.f, 32.f, 32.f,     // 32 → P3
                                            0.f, 10.f, 10.f, 74.f, 74.f,   // 64 → P4
                                            0.f, 0.f, 0.f, 128.f, 128.f,   // 128 → P5
                                            0.f, 0.f, 0.f, 600.f, 600.f,   // clamped to P5
                                            0.f, 1.f, 1.f, 5.f, 5.f})      // clamped to P2
                                 .view({6, 5});
  EXPECT_EQ(ToVector(AssignPyramidLevels(rois, strides, 64.0)), (std::vector<int64_t>{0, 1, 2, 3, 3, 0}));
  torch::manual_seed(2);
  std::vector<torch::Tensor> maps;
  for (int s : strides) maps.push_back(torch::randn({1, 2, 256 / s, 256 / s}));
  const torch::Tensor got = MultiLevelRoiAlign(maps, strides, rois, 3, 2, 64.0);
  const std::vector<int> level{0, 1, 2, 3, 3, 0};
  for (int i = 0; i < 6; ++i) {
    const torch::Tensor want = RoiAlign(maps[level[i]], rois.narrow(0, i, 1), 3, 1.0 / strides[level[i]], 2);
    EXPECT_TRUE(torch::allclose(got.narrow(0, i, 1), want)) << "roi " << i;
  }
}

}  // namespace
}  // namespace graspkit::nets
