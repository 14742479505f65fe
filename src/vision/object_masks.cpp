#include "graspkit/vision/object_masks.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <string>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/QR>
#include <opencv2/imgproc.hpp>

#include "graspkit/core/angles.h"
#include "graspkit/core/error.h"

namespace graspkit::vision {
namespace {

// The fewest sampled valid pixels a plane is fitted to.
constexpr int kMinPlanePoints = 10;

std::string SizeText(int width, int height) { return std::to_string(width) + "x" + std::to_string(height); }
std::string SizeText(const cv::Mat& m) { return SizeText(m.cols, m.rows); }

bool ValidDepth(float z) { return std::isfinite(z) && z > 0.0f; }

struct Plane {
  Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
  double d = 0.0;
  double Distance(const Eigen::Vector3d& p) const { return n.dot(p) + d; }
};

// Least-squares plane through the points `which` selects: through their centroid, normal along the
// covariance's smallest eigenvector.
Plane FitPlane(const std::vector<Eigen::Vector3d>& points, const std::vector<char>& which) {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  long count = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (which[i]) {
      centroid += points[i];
      ++count;
    }
  }
  centroid /= static_cast<double>(count);
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (which[i]) cov += (points[i] - centroid) * (points[i] - centroid).transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  Plane plane;
  plane.n = eig.eigenvectors().col(0).normalized();
  plane.d = -plane.n.dot(centroid);
  return plane;
}

int MarkInliers(const std::vector<Eigen::Vector3d>& points, const Plane& plane, double band,
                std::vector<char>& inlier) {
  int count = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    inlier[i] = std::abs(plane.Distance(points[i])) <= band;
    count += inlier[i];
  }
  return count;
}

// The image outline of the table: the convex hull of the largest connected group of inlier
// samples (on the sample grid, so that stray inliers on another surface do not widen it).
cv::Mat TableOutline(cv::Size image, int stride, const std::vector<cv::Point>& sample_px,
                     const std::vector<char>& inlier) {
  const int gw = (image.width + stride - 1) / stride, gh = (image.height + stride - 1) / stride;
  cv::Mat grid(gh, gw, CV_8UC1, cv::Scalar(0));
  for (std::size_t i = 0; i < sample_px.size(); ++i) {
    if (inlier[i]) grid.at<uchar>(sample_px[i].y / stride, sample_px[i].x / stride) = 255;
  }
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(grid, labels, stats, centroids, 8, CV_32S);
  int best = 0;
  for (int i = 1; i < n; ++i) {
    if (best == 0 || stats.at<int>(i, cv::CC_STAT_AREA) > stats.at<int>(best, cv::CC_STAT_AREA)) best = i;
  }
  cv::Mat outline(image, CV_8UC1, cv::Scalar(0));
  if (best == 0) return outline;
  std::vector<cv::Point> members;
  for (std::size_t i = 0; i < sample_px.size(); ++i) {
    const cv::Point& q = sample_px[i];
    if (inlier[i] && labels.at<int>(q.y / stride, q.x / stride) == best) members.push_back(q);
  }
  std::vector<cv::Point> hull;
  cv::convexHull(members, hull);
  cv::fillConvexPoly(outline, hull, cv::Scalar(255));
  // The hull runs through sample centres: reach the stride's worth of pixels beyond them too.
  if (stride > 1) cv::dilate(outline, outline, cv::getStructuringElement(cv::MORPH_RECT, {stride, stride}));
  return outline;
}

// The monomials x^i·y^j, i + j ≤ degree, of the pixel (u, v) scaled to about [−1, 1] over the
// image: the bow's terms.
Eigen::VectorXd BowTerms(int u, int v, int W, int H, int degree) {
  const double x = (2.0 * u - W) / W, y = (2.0 * v - H) / H;
  Eigen::VectorXd t((degree + 1) * (degree + 2) / 2);
  int k = 0;
  double xi = 1.0;
  for (int i = 0; i <= degree; ++i, xi *= x) {
    double term = xi;
    for (int j = 0; j <= degree - i; ++j, term *= y) t(k++) = term;
  }
  return t;
}

cv::Mat Ellipse(int size_px) { return cv::getStructuringElement(cv::MORPH_ELLIPSE, {size_px, size_px}); }

// A median of 8-bit values from their histogram.
int HistogramMedian(const std::array<long, 256>& hist, long total) {
  long seen = 0;
  for (int v = 0; v < 256; ++v) {
    seen += hist[v];
    if (2 * seen >= total) return v;
  }
  return 255;
}

}  // namespace

CameraIntrinsics KinectV1LikeIntrinsics() { return {585.0, 585.0, 320.0, 240.0, 640, 480, {}}; }

TablePlaneParams CornellTablePlaneParams() {
  TablePlaneParams p;
  p.camera = {470.0, 470.0, 140.0, 680.0, 640, 480, {}};
  p.depth_value = DepthValue::kRange;
  p.bow_degree = 3;
  p.height_threshold_m = 0.0025;
  return p;
}

namespace {

// LabelComponents with the pixels of `cut` (when not empty) cleared after the opening and closing,
// so that the closing cannot join again what the cut separates.
ObjectMasks CleanAndLabel(const cv::Mat& binary, int opening_px, int min_area_px, const cv::Mat& cut) {
  cv::Mat clean = binary != 0;
  if (opening_px > 1) {
    const cv::Mat k = Ellipse(opening_px);
    cv::morphologyEx(clean, clean, cv::MORPH_OPEN, k);
    cv::morphologyEx(clean, clean, cv::MORPH_CLOSE, k);
  }
  if (!cut.empty()) clean.setTo(0, cut);
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(clean, labels, stats, centroids, 8, CV_32S);
  std::vector<int> kept;  // original labels, in raster order of their first pixel
  for (int i = 1; i < n; ++i) {
    if (stats.at<int>(i, cv::CC_STAT_AREA) >= min_area_px) kept.push_back(i);
  }
  std::stable_sort(kept.begin(), kept.end(), [&](int a, int b) {
    return stats.at<int>(a, cv::CC_STAT_AREA) > stats.at<int>(b, cv::CC_STAT_AREA);
  });
  std::vector<int> relabel(n, 0);
  ObjectMasks out;
  for (std::size_t k = 0; k < kept.size(); ++k) {
    relabel[kept[k]] = static_cast<int>(k) + 1;
    out.areas_px.push_back(stats.at<int>(kept[k], cv::CC_STAT_AREA));
  }
  out.count = static_cast<int>(kept.size());
  for (int r = 0; r < labels.rows; ++r) {
    int* row = labels.ptr<int>(r);
    for (int c = 0; c < labels.cols; ++c) row[c] = relabel[row[c]];
  }
  out.labels = labels;
  return out;
}

}  // namespace

ObjectMasks LabelComponents(const cv::Mat& binary, int opening_px, int min_area_px) {
  GRASPKIT_CHECK_ARG(
      !binary.empty() && binary.type() == CV_8UC1, "object mask must be a non-empty CV_8UC1 image, got ",
      binary.empty() ? std::string("an empty one") : "type " + cv::typeToString(binary.type()));
  GRASPKIT_CHECK_ARG(opening_px >= 0, "opening must be >= 0 px, got ", opening_px);
  GRASPKIT_CHECK_ARG(min_area_px >= 0, "minimum object area must be >= 0 px, got ", min_area_px);
  return CleanAndLabel(binary, opening_px, min_area_px, cv::Mat());
}

ObjectMasks ObjectMasksFromDepth(const cv::Mat& depth_m, const TablePlaneParams& p) {
  p.camera.Validate();
  GRASPKIT_CHECK_ARG(std::isfinite(p.height_threshold_m) && p.height_threshold_m > 0,
                     "height threshold must be finite and > 0 m, got ", p.height_threshold_m);
  GRASPKIT_CHECK_ARG(p.max_height_m > p.height_threshold_m, "maximum object height ", p.max_height_m,
                     " m must be above the height threshold ", p.height_threshold_m, " m");
  GRASPKIT_CHECK_ARG(std::isfinite(p.inlier_distance_m) && p.inlier_distance_m > 0,
                     "plane inlier distance must be finite and > 0 m, got ", p.inlier_distance_m);
  GRASPKIT_CHECK_ARG(p.ransac_iterations >= 1, "RANSAC iterations must be >= 1, got ", p.ransac_iterations);
  GRASPKIT_CHECK_ARG(p.ransac_window > 0 && p.ransac_window <= 1, "RANSAC window must be in (0, 1], got ",
                     p.ransac_window);
  GRASPKIT_CHECK_ARG(p.bow_degree >= 0 && p.bow_degree <= 4, "table bow degree must be in [0, 4], got ",
                     p.bow_degree);
  GRASPKIT_CHECK_ARG(p.depth_jump_m > 0, "depth jump must be > 0 m (+inf for none), got ", p.depth_jump_m);
  GRASPKIT_CHECK_ARG(p.fill_holes_px >= 0, "hole fill distance must be >= 0 px, got ", p.fill_holes_px);
  GRASPKIT_CHECK_ARG(p.sample_stride_px >= 1, "sample stride must be >= 1 px, got ", p.sample_stride_px);
  GRASPKIT_CHECK_ARG(p.min_inlier_fraction > 0 && p.min_inlier_fraction <= 1,
                     "minimum plane inlier fraction must be in (0, 1], got ", p.min_inlier_fraction);
  GRASPKIT_CHECK_DATA(!depth_m.empty() && depth_m.type() == CV_32FC1,
                      "depth image must be CV_32FC1 metres, got ",
                      depth_m.empty() ? std::string("an empty image") : cv::typeToString(depth_m.type()));
  GRASPKIT_CHECK_DATA(depth_m.cols == p.camera.width && depth_m.rows == p.camera.height, "depth image is ",
                      SizeText(depth_m), ", camera is ", SizeText(p.camera.width, p.camera.height));

  // The point at depth value 1 of every pixel (undistorted once, not per use): Z = 1, or unit range.
  const int W = depth_m.cols, H = depth_m.rows;
  std::vector<Eigen::Vector3d> ray(static_cast<std::size_t>(W) * H);
  for (int v = 0; v < H; ++v) {
    for (int u = 0; u < W; ++u) {
      const Eigen::Vector3d r = Deproject(p.camera, u, v, 1.0);
      ray[static_cast<std::size_t>(v) * W + u] = p.depth_value == DepthValue::kRange ? r.normalized() : r;
    }
  }
  auto point_at = [&](int u, int v, float z) { return ray[static_cast<std::size_t>(v) * W + u] * double(z); };

  std::vector<Eigen::Vector3d> points;
  std::vector<cv::Point> sample_px;
  const int stride = p.sample_stride_px;
  long sampled = 0;
  for (int v = stride / 2; v < H; v += stride) {
    for (int u = stride / 2; u < W; u += stride) {
      ++sampled;
      const float z = depth_m.at<float>(v, u);
      if (!ValidDepth(z)) continue;
      points.push_back(point_at(u, v, z));
      sample_px.emplace_back(u, v);
    }
  }
  const int n = static_cast<int>(points.size());
  GRASPKIT_CHECK_DATA(n >= kMinPlanePoints, "too few valid depth pixels for a table plane: ", n, " of the ",
                      sampled, " sampled (every ", stride, " px) hold a finite depth > 0, need ",
                      kMinPlanePoints);

  // RANSAC: the plane through 3 random samples that most samples lie close to. rng() % n rather
  // than std::uniform_int_distribution keeps the draws the same with every standard library.
  // The samples RANSAC sees: those in the central window (all of them at ransac_window 1).
  std::vector<int> central;
  {
    const double half_w = 0.5 * p.ransac_window * W, half_h = 0.5 * p.ransac_window * H;
    for (int i = 0; i < n; ++i) {
      if (std::abs(sample_px[i].x + 0.5 - 0.5 * W) <= half_w && std::abs(sample_px[i].y + 0.5 - 0.5 * H) <= half_h) {
        central.push_back(i);
      }
    }
  }
  GRASPKIT_CHECK_DATA(central.size() >= static_cast<std::size_t>(kMinPlanePoints),
                      "too few valid depth pixels in the central ", 100.0 * p.ransac_window,
                      "% of the image for a table plane: ", central.size(), ", need ", kMinPlanePoints);
  const std::size_t m = central.size();
  std::mt19937_64 rng(p.seed);
  std::vector<char> inlier(n, 0);
  Plane best;
  int best_count = -1;
  for (int it = 0; it < p.ransac_iterations; ++it) {
    const std::size_t i = central[rng() % m], j = central[rng() % m], k = central[rng() % m];
    const Eigen::Vector3d normal = (points[j] - points[i]).cross(points[k] - points[i]);
    if (normal.norm() < 1e-12) continue;  // repeated or collinear samples
    Plane candidate;
    candidate.n = normal.normalized();
    candidate.d = -candidate.n.dot(points[i]);
    int count = 0;
    for (int c : central) count += std::abs(candidate.Distance(points[c])) <= p.inlier_distance_m;
    if (count > best_count) {
      best = candidate;
      best_count = count;
    }
  }
  GRASPKIT_CHECK_DATA(best_count >= 3, "no table plane: the ", m, " sampled depth points RANSAC saw (in the central ",
                      100.0 * p.ransac_window, "% of the image) are all collinear");
  // Least squares on the inliers, twice: the refit plane gathers the inliers it is refit to.
  int count = MarkInliers(points, best, p.inlier_distance_m, inlier);
  for (int round = 0; round < 2 && count >= 3; ++round) {
    const Plane refit = FitPlane(points, inlier);
    const int refit_count = MarkInliers(points, refit, p.inlier_distance_m, inlier);
    if (refit_count < 3) break;
    best = refit;
    count = refit_count;
  }
  count = MarkInliers(points, best, p.inlier_distance_m, inlier);
  // The plane's support among the samples RANSAC saw (all of them at ransac_window 1): a table
  // under the centre of a frame mostly filled by a floor is still a table.
  int central_count = 0;
  for (int c : central) central_count += inlier[c];
  const double fraction = static_cast<double>(central_count) / static_cast<double>(m);
  GRASPKIT_CHECK_DATA(fraction >= p.min_inlier_fraction, "no table plane: the best plane holds ",
                      100.0 * fraction, "% of the ", m, " sampled valid depth pixels",
                      p.ransac_window < 1 ? " in the RANSAC window" : "", " within ", 1000.0 * p.inlier_distance_m,
                      " mm, need ", 100.0 * p.min_inlier_fraction, "%");
  if (best.d < 0) {  // turn the normal towards the camera (the origin of C)
    best.n = -best.n;
    best.d = -best.d;
  }
  // The table's bow: the inliers' heights as a polynomial in (u, v), by least squares; the bent
  // surface gathers the inliers it is refit to (a corner that bends out of the plane's band).
  const int terms = (p.bow_degree + 1) * (p.bow_degree + 2) / 2;
  Eigen::VectorXd bow = Eigen::VectorXd::Zero(terms);
  std::vector<Eigen::VectorXd> sample_terms;
  if (p.bow_degree > 0) {
    for (const cv::Point& q : sample_px) sample_terms.push_back(BowTerms(q.x, q.y, W, H, p.bow_degree));
    std::vector<char> on_surface = inlier;
    for (int round = 0; round < 3; ++round) {
      const int m = static_cast<int>(std::count(on_surface.begin(), on_surface.end(), 1));
      if (m < 2 * terms) break;
      Eigen::MatrixXd A(m, terms);
      Eigen::VectorXd b(m);
      for (int i = 0, row = 0; i < n; ++i) {
        if (!on_surface[i]) continue;
        A.row(row) = sample_terms[i].transpose();
        b(row++) = best.Distance(points[i]);
      }
      bow = A.colPivHouseholderQr().solve(b);
      for (int i = 0; i < n; ++i) {
        on_surface[i] = std::abs(best.Distance(points[i]) - sample_terms[i].dot(bow)) <= p.inlier_distance_m;
      }
    }
  }

  const cv::Mat outline =
      p.within_table ? TableOutline(depth_m.size(), stride, sample_px, inlier) : cv::Mat();
  cv::Mat object(depth_m.size(), CV_8UC1, cv::Scalar(0));
  cv::Mat hole(depth_m.size(), CV_8UC1, cv::Scalar(0));
  for (int v = 0; v < H; ++v) {
    const float* row = depth_m.ptr<float>(v);
    uchar* out = object.ptr<uchar>(v);
    for (int u = 0; u < W; ++u) {
      if (!ValidDepth(row[u])) {
        hole.at<uchar>(v, u) = 255;
        continue;
      }
      double height = best.Distance(point_at(u, v, row[u]));
      if (p.bow_degree > 0) height -= BowTerms(u, v, W, H, p.bow_degree).dot(bow);
      if (height > p.height_threshold_m && height <= p.max_height_m) out[u] = 255;
    }
  }
  // Holes take the class of the nearest valid pixel (scattered dropouts on an object would
  // otherwise be widened by the opening); large holes stay background.
  if (p.fill_holes_px > 0 && cv::countNonZero(hole) > 0) {
    cv::Mat distance, nearest;
    cv::distanceTransform(hole, distance, nearest, cv::DIST_L2, cv::DIST_MASK_5, cv::DIST_LABEL_PIXEL);
    double max_label = 0;
    cv::minMaxLoc(nearest, nullptr, &max_label);
    std::vector<uchar> class_of(static_cast<std::size_t>(max_label) + 1, 0);
    for (int v = 0; v < H; ++v) {
      for (int u = 0; u < W; ++u) {
        if (!hole.at<uchar>(v, u)) class_of[nearest.at<int>(v, u)] = object.at<uchar>(v, u);
      }
    }
    for (int v = 0; v < H; ++v) {
      for (int u = 0; u < W; ++u) {
        if (hole.at<uchar>(v, u) && distance.at<float>(v, u) <= p.fill_holes_px) {
          object.at<uchar>(v, u) = class_of[nearest.at<int>(v, u)];
        }
      }
    }
  }
  // Both pixels of a depth jump: the cut between surfaces that touch in the image.
  cv::Mat jump(depth_m.size(), CV_8UC1, cv::Scalar(0));
  if (std::isfinite(p.depth_jump_m)) {
    for (int v = 0; v < H; ++v) {
      const float* row = depth_m.ptr<float>(v);
      const float* below = v + 1 < H ? depth_m.ptr<float>(v + 1) : nullptr;
      for (int u = 0; u < W; ++u) {
        if (!ValidDepth(row[u])) continue;
        if (u + 1 < W && ValidDepth(row[u + 1]) && std::abs(row[u + 1] - row[u]) > p.depth_jump_m) {
          jump.at<uchar>(v, u) = jump.at<uchar>(v, u + 1) = 255;
        }
        if (below && ValidDepth(below[u]) && std::abs(below[u] - row[u]) > p.depth_jump_m) {
          jump.at<uchar>(v, u) = jump.at<uchar>(v + 1, u) = 255;
        }
      }
    }
  }
  ObjectMasks masks = CleanAndLabel(object, p.opening_px, p.min_area_px, jump);
  if (p.within_table && masks.count > 0) {
    // Whole components are kept or dropped: a wall rising from the table's edge has pixels inside
    // the outline too, but most of it lies outside.
    std::vector<int> inside(masks.count + 1, 0);
    for (int v = 0; v < H; ++v) {
      const int* label = masks.labels.ptr<int>(v);
      const uchar* in = outline.ptr<uchar>(v);
      for (int u = 0; u < W; ++u) inside[label[u]] += label[u] > 0 && in[u] != 0;
    }
    cv::Mat kept(depth_m.size(), CV_8UC1, cv::Scalar(0));
    for (int v = 0; v < H; ++v) {
      const int* label = masks.labels.ptr<int>(v);
      uchar* out = kept.ptr<uchar>(v);
      for (int u = 0; u < W; ++u) {
        out[u] = label[u] > 0 && 2 * inside[label[u]] > masks.areas_px[label[u] - 1] ? 255 : 0;
      }
    }
    masks = LabelComponents(kept, 0, 0);
  }
  masks.plane = TablePlane{best.n, best.d, fraction};
  return masks;
}

ObjectMasks ObjectMasksFromColour(const cv::Mat& bgr, const ColourMaskParams& p) {
  GRASPKIT_CHECK_ARG(!bgr.empty() && bgr.type() == CV_8UC3,
                     "colour masks need a non-empty CV_8UC3 image, got ",
                     bgr.empty() ? std::string("an empty one") : cv::typeToString(bgr.type()));
  GRASPKIT_CHECK_ARG(p.chroma_delta > 0 && p.darker_delta > 0 && p.lighter_delta > 0,
                     "colour deltas must be > 0, got chroma ", p.chroma_delta, ", darker ", p.darker_delta,
                     ", lighter ", p.lighter_delta);
  cv::Mat lab;
  cv::cvtColor(bgr, lab, cv::COLOR_BGR2Lab);

  // The table colour: the median of the central half, where the table is in a table-top scene.
  const cv::Rect centre(bgr.cols / 4, bgr.rows / 4, std::max(1, bgr.cols / 2), std::max(1, bgr.rows / 2));
  std::array<std::array<long, 256>, 3> hist{};
  for (int r = centre.y; r < centre.y + centre.height; ++r) {
    const cv::Vec3b* row = lab.ptr<cv::Vec3b>(r);
    for (int c = centre.x; c < centre.x + centre.width; ++c) {
      for (int ch = 0; ch < 3; ++ch) ++hist[ch][row[c][ch]];
    }
  }
  const long total = static_cast<long>(centre.area());
  const int table_l = HistogramMedian(hist[0], total), table_a = HistogramMedian(hist[1], total),
            table_b = HistogramMedian(hist[2], total);

  cv::Mat table(bgr.size(), CV_8UC1, cv::Scalar(0));
  for (int r = 0; r < lab.rows; ++r) {
    const cv::Vec3b* row = lab.ptr<cv::Vec3b>(r);
    uchar* out = table.ptr<uchar>(r);
    for (int c = 0; c < lab.cols; ++c) {
      const double dl = double(row[c][0]) - table_l;
      const double chroma = std::hypot(double(row[c][1]) - table_a, double(row[c][2]) - table_b);
      const bool differs = chroma > p.chroma_delta || dl < -p.darker_delta || dl > p.lighter_delta;
      out[c] = differs ? 0 : 255;
    }
  }
  // The table region is its largest connected part; the objects are its holes.
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(table, labels, stats, centroids, 4, CV_32S);
  int best = 0;
  for (int i = 1; i < n; ++i) {
    if (best == 0 || stats.at<int>(i, cv::CC_STAT_AREA) > stats.at<int>(best, cv::CC_STAT_AREA)) best = i;
  }
  cv::Mat object(bgr.size(), CV_8UC1, cv::Scalar(0));
  if (best != 0) {
    const cv::Mat rest = labels != best;
    cv::Mat hole_labels;
    const int holes = cv::connectedComponents(rest, hole_labels, 8, CV_32S);
    std::vector<char> touches_border(holes, 0);
    for (int c = 0; c < bgr.cols; ++c) {
      touches_border[hole_labels.at<int>(0, c)] = 1;
      touches_border[hole_labels.at<int>(bgr.rows - 1, c)] = 1;
    }
    for (int r = 0; r < bgr.rows; ++r) {
      touches_border[hole_labels.at<int>(r, 0)] = 1;
      touches_border[hole_labels.at<int>(r, bgr.cols - 1)] = 1;
    }
    for (int r = 0; r < bgr.rows; ++r) {
      const int* in = hole_labels.ptr<int>(r);
      const uchar* is_rest = rest.ptr<uchar>(r);
      uchar* out = object.ptr<uchar>(r);
      for (int c = 0; c < bgr.cols; ++c) out[c] = is_rest[c] && !touches_border[in[c]] ? 255 : 0;
    }
  }
  return LabelComponents(object, p.opening_px, p.min_area_px);
}

double MaskIoU(const cv::Mat& a, const cv::Mat& b) {
  for (const cv::Mat* m : {&a, &b}) {
    GRASPKIT_CHECK_ARG(!m->empty() && (m->type() == CV_8UC1 || m->type() == CV_32SC1),
                       "masks must be non-empty CV_8UC1 or CV_32SC1, got ",
                       m->empty() ? std::string("an empty one") : cv::typeToString(m->type()));
  }
  GRASPKIT_CHECK_ARG(a.size() == b.size(), "masks differ in size: ", SizeText(a), " and ", SizeText(b));
  const cv::Mat fa = a != 0, fb = b != 0;
  const int uni = cv::countNonZero(fa | fb);
  if (uni == 0) return 1.0;
  return static_cast<double>(cv::countNonZero(fa & fb)) / uni;
}

cv::Mat BackgroundDifferenceMask(const cv::Mat& bgr, const cv::Mat& background, const BackgroundParams& p) {
  GRASPKIT_CHECK_ARG(std::isfinite(p.threshold) && p.threshold >= 0,
                     "background threshold must be >= 0, got ", p.threshold);
  GRASPKIT_CHECK_ARG(p.opening_px >= 0, "opening must be >= 0 px, got ", p.opening_px);
  GRASPKIT_CHECK_DATA(!bgr.empty() && bgr.type() == CV_8UC3, "image must be 8-bit BGR (CV_8UC3), got ",
                      bgr.empty() ? std::string("an empty image") : cv::typeToString(bgr.type()));
  GRASPKIT_CHECK_DATA(
      !background.empty() && background.type() == CV_8UC3, "background must be 8-bit BGR (CV_8UC3), got ",
      background.empty() ? std::string("an empty image") : cv::typeToString(background.type()));
  GRASPKIT_CHECK_DATA(bgr.size() == background.size(), "background is ", SizeText(background), ", image is ",
                      SizeText(bgr));
  cv::Mat diff;
  cv::absdiff(bgr, background, diff);
  cv::Mat channels[3];
  cv::split(diff, channels);
  cv::Mat largest = cv::max(cv::max(channels[0], channels[1]), channels[2]);
  cv::Mat mask = largest > p.threshold;  // 255 where true
  if (p.opening_px > 1) cv::morphologyEx(mask, mask, cv::MORPH_OPEN, Ellipse(p.opening_px));
  return mask;
}

cv::Mat ApplyForegroundMask(const cv::Mat& bgr, const cv::Mat& mask, const cv::Scalar& fill) {
  GRASPKIT_CHECK_ARG(!bgr.empty() && bgr.type() == CV_8UC3, "image must be 8-bit BGR (CV_8UC3), got ",
                     bgr.empty() ? std::string("an empty image") : cv::typeToString(bgr.type()));
  GRASPKIT_CHECK_ARG(!mask.empty() && mask.type() == CV_8UC1, "mask must be CV_8UC1, got ",
                     mask.empty() ? std::string("an empty image") : cv::typeToString(mask.type()));
  GRASPKIT_CHECK_ARG(bgr.size() == mask.size(), "mask is ", SizeText(mask), ", image is ", SizeText(bgr));
  cv::Mat out = bgr.clone();
  out.setTo(fill, mask == 0);
  return out;
}

std::vector<RotatedBox> ObjectBoxesOfLabels(const cv::Mat& labels) {
  ObjectMasks masks;
  masks.labels = labels;
  double hi = 0;
  if (!labels.empty()) cv::minMaxLoc(labels, nullptr, &hi);
  masks.count = static_cast<int>(hi);
  return ObjectBoxes(masks);
}

std::vector<RotatedBox> ObjectBoxes(const ObjectMasks& masks) {
  if (masks.count == 0) return {};
  GRASPKIT_CHECK_ARG(
      !masks.labels.empty() && masks.labels.type() == CV_32SC1,
      "object labels must be a non-empty CV_32SC1 image, got ",
      masks.labels.empty() ? std::string("an empty one") : cv::typeToString(masks.labels.type()));
  std::vector<std::vector<cv::Point>> pixels(masks.count);
  for (int r = 0; r < masks.labels.rows; ++r) {
    const int* row = masks.labels.ptr<int>(r);
    for (int c = 0; c < masks.labels.cols; ++c) {
      if (row[c] >= 1 && row[c] <= masks.count) pixels[row[c] - 1].emplace_back(c, r);
    }
  }
  std::vector<RotatedBox> boxes;
  for (const std::vector<cv::Point>& px : pixels) {
    if (px.empty()) {
      boxes.push_back(RotatedBox{std::nan(""), std::nan(""), 0, 0, 0});
      continue;
    }
    const cv::RotatedRect rect = cv::minAreaRect(px);
    cv::Point2f q[4];
    rect.points(q);  // consecutive corners
    const Eigen::Vector2d e0(q[1].x - q[0].x, q[1].y - q[0].y), e1(q[2].x - q[1].x, q[2].y - q[1].y);
    const Eigen::Vector2d& along = e0.norm() >= e1.norm() ? e0 : e1;
    RotatedBox b;
    b.x = rect.center.x;
    b.y = rect.center.y;
    b.w = std::max(e0.norm(), e1.norm()) + 1.0;
    b.h = std::min(e0.norm(), e1.norm()) + 1.0;
    b.theta = along.norm() > 0 ? WrapHalfPi(std::atan2(-along.y(), along.x())) : 0.0;
    boxes.push_back(b);
  }
  return boxes;
}

cv::Mat MaskOverlay(const cv::Mat& bgr, const ObjectMasks& masks, double alpha) {
  GRASPKIT_CHECK_ARG(!bgr.empty() && bgr.type() == CV_8UC3, "image must be 8-bit BGR (CV_8UC3), got ",
                     bgr.empty() ? std::string("an empty image") : cv::typeToString(bgr.type()));
  GRASPKIT_CHECK_ARG(masks.labels.type() == CV_32SC1 && masks.labels.size() == bgr.size(),
                     "object labels must be CV_32SC1 of the image's size ", SizeText(bgr), ", got ",
                     cv::typeToString(masks.labels.type()), " ", SizeText(masks.labels));
  GRASPKIT_CHECK_ARG(alpha >= 0 && alpha <= 1, "overlay alpha must be in [0, 1], got ", alpha);
  // Hues spread by the golden angle: neighbouring labels get distinct colours.
  std::vector<cv::Vec3b> colour(masks.count + 1);
  for (int i = 1; i <= masks.count; ++i) {
    cv::Mat hsv(1, 1, CV_8UC3, cv::Scalar(std::fmod(i * 137.508, 360.0) / 2.0, 255, 255)), rgb;
    cv::cvtColor(hsv, rgb, cv::COLOR_HSV2BGR);
    colour[i] = rgb.at<cv::Vec3b>(0, 0);
  }
  cv::Mat out = bgr.clone();
  for (int r = 0; r < out.rows; ++r) {
    const int* label = masks.labels.ptr<int>(r);
    cv::Vec3b* px = out.ptr<cv::Vec3b>(r);
    for (int c = 0; c < out.cols; ++c) {
      if (label[c] < 1 || label[c] > masks.count) continue;
      for (int ch = 0; ch < 3; ++ch) {
        px[c][ch] = cv::saturate_cast<uchar>((1.0 - alpha) * px[c][ch] + alpha * colour[label[c]][ch]);
      }
    }
  }
  const std::vector<RotatedBox> boxes = ObjectBoxes(masks);
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    if (!boxes[i].IsFinite()) continue;
    const Corners k = boxes[i].ToCorners();
    std::vector<cv::Point> poly;
    for (const Eigen::Vector2d& v : k) poly.emplace_back(cvRound(v.x()), cvRound(v.y()));
    const cv::Vec3b c = colour[i + 1];
    cv::polylines(out, poly, true, cv::Scalar(c[0], c[1], c[2]), 1, cv::LINE_AA);
  }
  return out;
}

}  // namespace graspkit::vision
