#include "graspkit/nets/letterbox.h"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

#include "graspkit/core/angles.h"
#include "graspkit/core/error.h"

namespace graspkit::nets {
namespace {

void CheckBgr(const cv::Mat& bgr) {
  GRASPKIT_CHECK_ARG(!bgr.empty(), "image: expected a non-empty image");
  GRASPKIT_CHECK_ARG(bgr.type() == CV_8UC3, "image: expected 8-bit 3-channel (CV_8UC3), got type ", bgr.type());
}

cv::Matx23d Compose(const cv::Matx23d& a, const cv::Matx23d& b) {  // a ∘ b
  const cv::Matx33d A(a(0, 0), a(0, 1), a(0, 2), a(1, 0), a(1, 1), a(1, 2), 0, 0, 1);
  const cv::Matx33d B(b(0, 0), b(0, 1), b(0, 2), b(1, 0), b(1, 1), b(1, 2), 0, 0, 1);
  const cv::Matx33d C = A * B;
  return cv::Matx23d(C(0, 0), C(0, 1), C(0, 2), C(1, 0), C(1, 1), C(1, 2));
}

}  // namespace

Letterbox FitLetterbox(cv::Size image, cv::Size canvas) {
  GRASPKIT_CHECK_ARG(image.width > 0 && image.height > 0, "image size: expected positive, got ", image.width, "x",
                     image.height);
  GRASPKIT_CHECK_ARG(canvas.width > 0 && canvas.height > 0, "canvas size: expected positive, got ", canvas.width,
                     "x", canvas.height);
  Letterbox box;
  box.scale = std::min(static_cast<double>(canvas.width) / image.width,
                       static_cast<double>(canvas.height) / image.height);
  box.offset_x = 0.5 * (canvas.width - box.scale * image.width);
  box.offset_y = 0.5 * (canvas.height - box.scale * image.height);
  return box;
}

cv::Mat ApplyLetterbox(const cv::Mat& bgr, const Letterbox& box, cv::Size canvas, const cv::Scalar& fill) {
  CheckBgr(bgr);
  const cv::Matx23d M(box.scale, 0, box.offset_x, 0, box.scale, box.offset_y);
  cv::Mat out;
  // Shrinking by an exact ratio with INTER_AREA avoids aliasing; warpAffine handles the offset.
  if (box.scale < 1.0) {
    cv::Mat small;
    const cv::Size size(static_cast<int>(std::lround(bgr.cols * box.scale)),
                        static_cast<int>(std::lround(bgr.rows * box.scale)));
    cv::resize(bgr, small, size, 0, 0, cv::INTER_AREA);
    const double sx = static_cast<double>(size.width) / bgr.cols, sy = static_cast<double>(size.height) / bgr.rows;
    const cv::Matx23d Ms(box.scale / sx, 0, box.offset_x, 0, box.scale / sy, box.offset_y);
    cv::warpAffine(small, out, Ms, canvas, cv::INTER_LINEAR, cv::BORDER_CONSTANT, fill);
  } else {
    cv::warpAffine(bgr, out, M, canvas, cv::INTER_LINEAR, cv::BORDER_CONSTANT, fill);
  }
  return out;
}

Grasp ImageToCanvas(const Grasp& g, const Letterbox& box) {
  Grasp out = g;
  out.x = box.scale * g.x + box.offset_x;
  out.y = box.scale * g.y + box.offset_y;
  out.w = box.scale * g.w;
  out.h = box.scale * g.h;
  return out;
}

namespace {
// Grasps and object boxes share the rectangle's fields; the inverse letterbox moves them alike.
template <typename Rect>
Rect RectCanvasToImage(Rect r, const Letterbox& box) {
  r.x = (r.x - box.offset_x) / box.scale;
  r.y = (r.y - box.offset_y) / box.scale;
  r.w /= box.scale;
  r.h /= box.scale;
  return r;
}
}  // namespace

Grasp CanvasToImage(const Grasp& g, const Letterbox& box) { return RectCanvasToImage(g, box); }

RotatedBox CanvasToImage(const RotatedBox& b, const Letterbox& box) { return RectCanvasToImage(b, box); }

cv::Mat CanvasMapToImage(const cv::Mat& canvas_map, const Letterbox& box, cv::Size image) {
  GRASPKIT_CHECK_ARG(!canvas_map.empty() && image.width > 0 && image.height > 0,
                     "CanvasMapToImage: expected a map and an image size");
  // image = (canvas − offset) / scale: the inverse letterbox as an affine warp.
  const cv::Matx23d canvas_to_image(1.0 / box.scale, 0, -box.offset_x / box.scale, 0, 1.0 / box.scale,
                                    -box.offset_y / box.scale);
  const bool floating = canvas_map.depth() == CV_32F || canvas_map.depth() == CV_64F;
  cv::Mat out;
  cv::warpAffine(canvas_map, out, canvas_to_image, image, floating ? cv::INTER_LINEAR : cv::INTER_NEAREST,
                 cv::BORDER_CONSTANT, cv::Scalar::all(0));
  return out;
}

cv::Mat WarpLabelsToCanvas(const cv::Mat& labels, const cv::Matx23d& image_to_canvas, cv::Size canvas) {
  GRASPKIT_CHECK_ARG(labels.type() == CV_32SC1, "object labels: expected CV_32SC1, got type ", labels.type());
  double lo = 0, hi = 0;
  cv::minMaxLoc(labels, &lo, &hi);
  GRASPKIT_CHECK_ARG(lo >= 0 && hi <= 65535, "object labels: expected values in 0..65535, got ", lo, "..", hi);
  cv::Mat narrow, warped, out;
  labels.convertTo(narrow, CV_16U);  // warpAffine takes no 32-bit integers
  cv::warpAffine(narrow, warped, image_to_canvas, canvas, cv::INTER_NEAREST, cv::BORDER_CONSTANT, cv::Scalar::all(0));
  warped.convertTo(out, CV_32S);
  return out;
}

Grasp TransformGrasp(const Grasp& g, const cv::Matx23d& M) {
  Corners c = g.ToCorners();
  for (Eigen::Vector2d& p : c) {
    const double x = M(0, 0) * p.x() + M(0, 1) * p.y() + M(0, 2);
    const double y = M(1, 0) * p.x() + M(1, 1) * p.y() + M(1, 2);
    p = {x, y};
  }
  Grasp out = Grasp::FromCorners(c);
  out.score = g.score;
  return out;
}

cv::Scalar FillColour(const ModelConfig& config) {
  return cv::Scalar(std::lround(255 * config.pixel_mean[2]), std::lround(255 * config.pixel_mean[1]),
                    std::lround(255 * config.pixel_mean[0]));
}

CanvasSample AugmentToCanvas(const cv::Mat& bgr, const std::vector<Grasp>& grasps, cv::Size canvas,
                             const AugmentConfig& augment, const cv::Scalar& fill, std::mt19937_64& rng) {
  CheckBgr(bgr);
  const Letterbox box = FitLetterbox(bgr.size(), canvas);
  CanvasSample out;
  if (!augment.enabled) {
    out.bgr = ApplyLetterbox(bgr, box, canvas, fill);
    out.image_to_canvas = cv::Matx23d(box.scale, 0, box.offset_x, 0, box.scale, box.offset_y);
  } else {
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * u01(rng); };
    const double angle = DegToRad(uniform(-augment.rotation_deg, augment.rotation_deg));
    const double scale = box.scale * uniform(augment.scale_min, augment.scale_max);
    const double tx = uniform(-augment.translation, augment.translation) * canvas.width;
    const double ty = uniform(-augment.translation, augment.translation) * canvas.height;
    const bool flip = u01(rng) < augment.flip_probability;
    // p_canvas = C + t + R(angle) · S · F · (p − c_image); R turns counter-clockwise on screen.
    const double cx = 0.5 * bgr.cols, cy = 0.5 * bgr.rows;
    const cv::Matx23d centre(1, 0, -cx, 0, 1, -cy);
    const cv::Matx23d mirror(flip ? -1 : 1, 0, 0, 0, 1, 0);
    const double c = std::cos(angle) * scale, s = std::sin(angle) * scale;
    const cv::Matx23d rotate(c, s, 0.5 * canvas.width + tx, -s, c, 0.5 * canvas.height + ty);
    out.image_to_canvas = Compose(rotate, Compose(mirror, centre));
    cv::Mat src = bgr;
    cv::Matx23d M = out.image_to_canvas;
    if (scale < 0.75) {  // Pre-shrink so that the warp does not alias.
      const cv::Size size(std::max(1, static_cast<int>(std::lround(bgr.cols * scale))),
                          std::max(1, static_cast<int>(std::lround(bgr.rows * scale))));
      cv::resize(bgr, src, size, 0, 0, cv::INTER_AREA);
      const double sx = static_cast<double>(bgr.cols) / size.width, sy = static_cast<double>(bgr.rows) / size.height;
      M = Compose(M, cv::Matx23d(sx, 0, 0, 0, sy, 0));
    }
    cv::warpAffine(src, out.bgr, M, canvas, cv::INTER_LINEAR, cv::BORDER_CONSTANT, fill);

    // Photometric: per-channel gain, contrast about the mean, additive brightness.
    const double contrast = uniform(1.0 - augment.contrast, 1.0 + augment.contrast);
    const double brightness = 255.0 * uniform(-augment.brightness, augment.brightness);
    cv::Vec3d gain;
    for (int k = 0; k < 3; ++k) gain[k] = uniform(1.0 - augment.colour, 1.0 + augment.colour);
    const cv::Scalar mean = cv::mean(out.bgr);
    const double grey = (mean[0] + mean[1] + mean[2]) / 3.0;
    cv::Mat channels[3];
    cv::split(out.bgr, channels);
    for (int k = 0; k < 3; ++k) {
      const double a = gain[k] * contrast;
      const double b = (1.0 - contrast) * grey + brightness;
      channels[k].convertTo(channels[k], CV_8U, a, b);
    }
    cv::merge(channels, 3, out.bgr);
  }
  for (const Grasp& g : grasps) {
    const Grasp t = TransformGrasp(g, out.image_to_canvas);
    if (t.x >= 0 && t.y >= 0 && t.x < canvas.width && t.y < canvas.height && t.w >= 1.0 && t.h >= 1.0) {
      out.grasps.push_back(t);
    }
  }
  return out;
}

}  // namespace graspkit::nets
