#include "graspkit/vision/table_plane.h"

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
#include "graspkit/vision/object_masks.h"
#include "mask_internal.h"

namespace graspkit::vision {
namespace {

using internal::CleanAndLabel;
using internal::Ellipse;
using internal::SizeText;

// The fewest sampled valid pixels a plane is fitted to.
constexpr int kMinPlanePoints = 10;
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

}  // namespace graspkit::vision
