#include "graspkit/synth/synth.h"

#include <Eigen/Dense>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <mutex>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <random>
#include <set>
#include <thread>

#include "graspkit/config/json_config.h"
#include "graspkit/core/angles.h"
#include "graspkit/core/error.h"
#include "graspkit/core/file_io.h"
#include "graspkit/core/grasp_pose.h"
#include "graspkit/sim/layout.h"
#include "graspkit/sim_bridge/frame_image.h"
#include "graspkit/vision/image_io.h"

namespace graspkit::sim {
namespace {

namespace fs = std::filesystem;
using Eigen::Matrix2d;
using Eigen::Vector2d;
using Eigen::Vector3d;

// ------------------------------------------------------------------ random numbers

// A uniform double in [0, 1) from mt19937's output, which the standard fixes bit for bit
// (std::uniform_real_distribution and std::shuffle are implementation-defined).
class Rng {
 public:
  Rng(std::uint32_t seed, std::uint32_t index, std::uint32_t stream) {
    std::seed_seq seq{seed, index, stream, 0x53594e54u /* "SYNT" */};
    g_.seed(seq);
  }
  double Uniform01() { return (static_cast<double>(g_()) + 0.5) / 4294967296.0; }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform01(); }
  double Symmetric(double half) { return Uniform(-half, half); }
  int Index(int n) { return std::min(n - 1, static_cast<int>(Uniform01() * n)); }

 private:
  std::mt19937 g_;
};

// Separate streams, so that one draw's count never shifts another's.
enum Stream : std::uint32_t { kObjects = 1, kPlacement = 2, kLooks = 3, kFitCheck = 4 };

// ------------------------------------------------------------------ footprints

// The footprint of object `name`'s YCB model: the extent of its mesh geoms in its frame O, from
// the compiled high-fidelity scene (the scans keep their own origins, so the built-in twin's
// footprint does not fit). Built once per model and folder in the process.
Footprint YcbFootprint(const fs::path& asset_dir, const std::string& name) {
  static std::mutex mutex;
  static std::map<std::pair<std::string, std::string>, Footprint> cache;
  std::lock_guard<std::mutex> lock(mutex);
  const auto key = std::make_pair(asset_dir.string(), name);
  if (const auto it = cache.find(key); it != cache.end()) return it->second;
  SceneParams cell;
  cell.fidelity = SceneFidelity::kHighFidelity;
  cell.asset_dir = asset_dir;
  ObjectPlacement o;
  o.model = BuiltinObject(name);
  cell.objects = {o};
  const Scene scene(cell);
  std::vector<cv::Point2f> points;
  for (const Vector3d& p_O : scene.ObjectMeshVertices(0)) {
    points.emplace_back(static_cast<float>(p_O.x()), static_cast<float>(p_O.y()));
  }
  GRASPKIT_CHECK_DATA(points.size() >= 3, "the YCB model of ", name, " in ", asset_dir.string(),
                      " has no mesh");
  // The scans lie at an angle in their frames: the least rectangle, not the axis-aligned one.
  const cv::RotatedRect r = cv::minAreaRect(points);
  Footprint f;
  f.centre_O = Vector2d(r.center.x, r.center.y);
  f.half_m = Vector2d(r.size.width, r.size.height) / 2;
  f.yaw_O = DegToRad(r.angle);
  return cache.emplace(key, f).first->second;
}

bool HighFidelity(const SynthParams& p) { return p.scene.fidelity == SceneFidelity::kHighFidelity; }

// The footprint synth places object `name` by: its YCB model's in the high-fidelity cell.
Footprint FootprintFor(const SynthParams& p, const std::string& name) {
  return HighFidelity(p) ? YcbFootprint(p.scene.asset_dir, name) : FootprintOf(BuiltinObject(name));
}

constexpr int kPlacementTries = 2000;

// The footprints one after the other by the layout's one gap rule (graspkit/sim/layout.h), each at
// the first of `kPlacementTries` random poses inside the area and clear of those placed; nullopt
// for one that found no place.
std::vector<std::optional<PlanarPose>> PlaceFootprints(const std::vector<Footprint>& fs, const Vector2d& area_half,
                                                       double clearance, Rng& rng) {
  PackParams pack;
  pack.area_half_m = area_half;
  pack.gap_m = clearance;
  pack.tries_per_object = kPlacementTries;
  return PackFootprints(fs, pack, [&] {
    PlanarPose p;
    p.x_m = rng.Symmetric(area_half.x());
    p.y_m = rng.Symmetric(area_half.y());
    p.yaw_rad = rng.Symmetric(kPi);
    return p;
  });
}

// ------------------------------------------------------------------ drawing a scene

// n object names in draw order: distinct while the list lasts, then repeats.
std::vector<std::string> DrawNames(const std::vector<std::string>& objects, int n, Rng& rng) {
  std::vector<std::string> pool = objects;
  // Fisher-Yates with our own uniform draws.
  for (int i = static_cast<int>(pool.size()) - 1; i > 0; --i) std::swap(pool[i], pool[rng.Index(i + 1)]);
  std::vector<std::string> names;
  for (int i = 0; i < n; ++i) {
    names.push_back(i < static_cast<int>(pool.size()) ? pool[i]
                                                      : objects[rng.Index(static_cast<int>(objects.size()))]);
  }
  return names;
}

std::array<double, 4> Mix(const std::array<double, 4>& a, const Vector3d& b, double t) {
  return {a[0] + t * (b.x() - a[0]), a[1] + t * (b.y() - a[1]), a[2] + t * (b.z() - a[2]), a[3]};
}

// Each distinct colour of the object moved towards a random one.
void VaryColours(ObjectModel& m, Rng& rng) {
  std::map<std::array<double, 4>, std::array<double, 4>> recolour;
  for (PrimitiveGeom& g : m.geoms) {
    auto it = recolour.find(g.rgba);
    if (it == recolour.end()) {
      const Vector3d target(rng.Uniform01(), rng.Uniform01(), rng.Uniform01());
      it = recolour.emplace(g.rgba, Mix(g.rgba, target, rng.Uniform(0.2, 0.9))).first;
    }
    g.rgba = it->second;
  }
}

// Footprints by decreasing area, ties by name: the order objects are placed in.
std::vector<int> LargestFirst(const std::vector<Footprint>& fs, const std::vector<std::string>& names) {
  std::vector<int> order(fs.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    if (fs[a].area() != fs[b].area()) return fs[a].area() > fs[b].area();
    return names[a] < names[b];
  });
  return order;
}

// ------------------------------------------------------------------ labels from the mask

class LabelImage {
 public:
  explicit LabelImage(const RenderedFrame& f) : f_(f) {}
  // The label at the pixel nearest to p; 0 outside the image.
  int At(const Vector2d& p) const {
    const long u = std::lround(p.x()), v = std::lround(p.y());
    if (u < 0 || v < 0 || u >= f_.width || v >= f_.height) return 0;
    return f_.segmentation[static_cast<size_t>(v) * f_.width + u];
  }
  const RenderedFrame& frame() const { return f_; }

 private:
  const RenderedFrame& f_;
};

// The run of `label` through p along d: its edges at p + lo·d and p + hi·d, half-way between the
// last sample on the label and the first off it (0.25 px steps). Empty when p is not on the
// label or the run is longer than `max_px` either way.
struct Run {
  double lo = 0, hi = 0;
  double length() const { return hi - lo; }
};
std::optional<Run> RunThrough(const LabelImage& L, int label, const Vector2d& p, const Vector2d& d,
                              double max_px) {
  if (L.At(p) != label) return std::nullopt;
  constexpr double kStep = 0.25;
  Run r;
  for (int sign : {-1, 1}) {
    double s = 0;
    while (L.At(p + (s + sign * kStep) * d) == label) {
      s += sign * kStep;
      if (std::abs(s) > max_px) return std::nullopt;
    }
    (sign < 0 ? r.lo : r.hi) = s + sign * kStep / 2;
  }
  return r;
}

Vector2d Rotate(const Vector2d& d, double a) {
  return {std::cos(a) * d.x() - std::sin(a) * d.y(), std::sin(a) * d.x() + std::cos(a) * d.y()};
}

struct MaskGrasp {
  Vector2d centre;
  Vector2d closing;  // unit, pixels
  double width_px = 0;
};

// The closing direction through p within ±30° of d that gives the narrowest run (an antipodal
// pair across the local section: 5° steps, then 1° steps around the best), and the grasp
// centred on that run.
std::optional<MaskGrasp> NarrowestThrough(const LabelImage& L, int label, Vector2d p, Vector2d d,
                                          double max_px) {
  std::optional<MaskGrasp> best;
  for (const auto& [span_deg, step_deg] : {std::pair{30.0, 5.0}, std::pair{4.0, 1.0}}) {
    const Vector2d d0 = best ? best->closing : d;
    const Vector2d p0 = best ? best->centre : p;
    for (double a = -span_deg; a <= span_deg + 1e-9; a += step_deg) {
      const Vector2d da = Rotate(d0, DegToRad(a));
      const std::optional<Run> r = RunThrough(L, label, p0, da, max_px);
      if (!r) continue;
      if (!best || r->length() < best->width_px - 1e-9) {
        best = MaskGrasp{p0 + (r->lo + r->hi) / 2 * da, da, r->length()};
      }
    }
    if (!best) return std::nullopt;
  }
  return best;
}

// A grasp as its Cornell text gives it back: corners at 0.01 px, then Grasp::FromCorners. What
// is executed is exactly what is written.
std::string CornersText(const Grasp& g) {
  std::string out;
  char line[64];
  for (const Eigen::Vector2d& c : g.ToCorners()) {
    std::snprintf(line, sizeof line, "%.2f %.2f\n", c.x(), c.y());
    out += line;
  }
  return out;
}
Grasp AsWritten(const Grasp& g) {
  Corners c;
  const std::string text = CornersText(g);
  std::sscanf(text.c_str(), "%lf %lf %lf %lf %lf %lf %lf %lf", &c[0].x(), &c[0].y(), &c[1].x(), &c[1].y(),
              &c[2].x(), &c[2].y(), &c[3].x(), &c[3].y());
  return Grasp::FromCorners(c);
}

struct ObjectLabels {
  SynthObject object;
  std::vector<std::pair<Grasp, double>> grasps;  // with the local width, metres
};

// The box, and up to M antipodal grasps across the object's mask: centres on runs across its
// principal axis at evenly spread positions, each turned to the narrowest local section.
ObjectLabels LabelObject(const SynthParams& p, const SceneParams& cell, double max_opening_m,
                         const LabelImage& L, int k, const std::string& name) {
  ObjectLabels out;
  out.object.label = k + 1;
  out.object.name = name;
  const RenderedFrame& f = L.frame();
  std::vector<cv::Point> pts;
  for (int v = 0; v < f.height; ++v) {
    for (int u = 0; u < f.width; ++u) {
      if (f.segmentation[static_cast<size_t>(v) * f.width + u] == k + 1) pts.emplace_back(u, v);
    }
  }
  out.object.area_px = static_cast<long>(pts.size());
  if (pts.size() < 3) return out;
  const cv::RotatedRect rr = cv::minAreaRect(pts);
  cv::Point2f c[4];
  rr.points(c);
  const Vector2d e01(c[1].x - c[0].x, c[1].y - c[0].y), e12(c[2].x - c[1].x, c[2].y - c[1].y);
  const bool first_long = e01.norm() >= e12.norm();
  const Vector2d along = first_long ? e01 : e12;
  out.object.box = {rr.center.x, rr.center.y, along.norm(), (first_long ? e12 : e01).norm(),
                    WrapHalfPi(std::atan2(-along.y(), along.x()))};
  if (pts.size() < 30) return out;  // too small a view to grasp from

  // Principal axis of the mask.
  Vector2d mean = Vector2d::Zero();
  for (const cv::Point& q : pts) mean += Vector2d(q.x, q.y);
  mean /= static_cast<double>(pts.size());
  Matrix2d cov = Matrix2d::Zero();
  for (const cv::Point& q : pts) {
    const Vector2d d = Vector2d(q.x, q.y) - mean;
    cov += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Matrix2d> eig(cov);
  Vector2d axis = eig.eigenvectors().col(1);                          // the larger eigenvalue
  if (axis.x() < 0 || (axis.x() == 0 && axis.y() < 0)) axis = -axis;  // a fixed sign
  const Vector2d across(-axis.y(), axis.x());
  double t_lo = 1e9, t_hi = -1e9, s_lo = 1e9, s_hi = -1e9;
  for (const cv::Point& q : pts) {
    const Vector2d d = Vector2d(q.x, q.y) - mean;
    t_lo = std::min(t_lo, d.dot(axis));
    t_hi = std::max(t_hi, d.dot(axis));
    s_lo = std::min(s_lo, d.dot(across));
    s_hi = std::max(s_hi, d.dot(across));
  }

  const CameraIntrinsics& K = cell.camera;
  const double max_px = 2.0 * max_opening_m * K.fx / 0.3;  // generous: nearer than 0.3 m
  std::vector<MaskGrasp> found;
  const int positions = std::max(8, 3 * p.max_candidates);
  for (int j = 0; j < positions; ++j) {
    const double t = t_lo + (j + 0.5) / positions * (t_hi - t_lo);
    // The runs of the mask across the axis at t (two for the open jaws of a wrench, say).
    bool on = false;
    double run_start = 0;
    for (double s = s_lo - 2; s <= s_hi + 2.5; s += 0.5) {
      const bool here = L.At(mean + t * axis + s * across) == k + 1;
      if (here && !on) run_start = s;
      if (!here && on) {
        const Vector2d seed = mean + t * axis + (run_start + s - 0.5) / 2 * across;
        if (std::optional<MaskGrasp> g = NarrowestThrough(L, k + 1, seed, across, max_px))
          found.push_back(*g);
      }
      on = here;
    }
  }

  // Metric checks, and no two grasps at the same place and angle.
  std::vector<std::pair<Grasp, double>> kept;
  for (const MaskGrasp& m : found) {
    if (L.At(m.centre) != k + 1) continue;
    const long u = std::lround(m.centre.x()), v = std::lround(m.centre.y());
    const double z = f.depth_m[static_cast<size_t>(v) * f.width + u];
    if (!std::isfinite(z) || z <= 0.05 || z >= 5.0) continue;
    const double px_per_m = K.fx / z;
    const double width_m = m.width_px / px_per_m;
    if (width_m < p.min_width_m || width_m + p.opening_margin_m > max_opening_m) continue;
    Grasp g;
    g.x = m.centre.x();
    g.y = m.centre.y();
    g.theta = WrapHalfPi(std::atan2(-m.closing.y(), m.closing.x()));
    g.w = m.width_px + p.opening_margin_m * px_per_m;
    g.h = cell.gripper.jaw_m * px_per_m;
    const bool repeat = std::any_of(kept.begin(), kept.end(), [&](const auto& o) {
      return std::hypot(o.first.x - g.x, o.first.y - g.y) < 0.5 * g.h &&
             GraspAngleDistance(o.first.theta, g.theta) < DegToRad(15.0);
    });
    if (!repeat) kept.emplace_back(g, width_m);
  }
  // M of them, evenly spread along the object.
  const int n = static_cast<int>(kept.size());
  const int m = std::min(n, p.max_candidates);
  for (int i = 0; i < m; ++i) {
    const auto& [g, width_m] = kept[static_cast<size_t>((i + 0.5) * n / m)];
    out.grasps.emplace_back(AsWritten(g), width_m);
  }
  return out;
}

std::string LabelText(const std::vector<Grasp>& grasps) {
  std::string out;
  for (const Grasp& g : grasps) out += CornersText(g);
  return out;
}

}  // namespace

// ------------------------------------------------------------------ public

void SynthParams::Validate() const {
  GRASPKIT_CHECK_ARG(first_id >= kSynthFirstId && first_id <= kSynthLastId, "first id must be in [",
                     kSynthFirstId, ", ", kSynthLastId, "] (Cornell's own ids are 0100-1034), got ",
                     first_id);
  GRASPKIT_CHECK_ARG(scenes >= 1 && scenes <= kSynthLastId - first_id + 1,
                     "the number of scenes must be in [1, ", kSynthLastId - first_id + 1, "] (ids pcd",
                     first_id, "..pcd", kSynthLastId, "), got ", scenes);
  GRASPKIT_CHECK_ARG(!objects.empty(), "synth needs at least one object");
  for (const std::string& o : objects) BuiltinObject(o);  // names the unknown one and the choices
  GRASPKIT_CHECK_ARG(max_candidates >= 1 && max_candidates <= 50,
                     "grasp candidates an object must be in [1, 50], got ", max_candidates);
  GRASPKIT_CHECK_ARG(jobs >= 1 && jobs <= 256, "jobs must be in [1, 256], got ", jobs);
  GRASPKIT_CHECK_ARG(area_half_m.allFinite() && area_half_m.minCoeff() > 0 &&
                         area_half_m.x() <= scene.platform.half_size_m.x() &&
                         area_half_m.y() <= scene.platform.half_size_m.y(),
                     "the placement area must be > 0 and inside the platform, got half sizes (",
                     area_half_m.x(), ", ", area_half_m.y(), ") m");
  GRASPKIT_CHECK_ARG(std::isfinite(clearance_m) && clearance_m >= 0, "clearance must be >= 0, got ",
                     clearance_m);
  GRASPKIT_CHECK_ARG(std::isfinite(settle_s) && settle_s >= 0, "settle time must be >= 0, got ", settle_s);
  GRASPKIT_CHECK_ARG(std::isfinite(camera_shift_m) && camera_shift_m >= 0 && camera_shift_m <= 0.1,
                     "camera shift must be in [0, 0.1] m, got ", camera_shift_m);
  GRASPKIT_CHECK_ARG(std::isfinite(camera_tilt_deg) && camera_tilt_deg >= 0 && camera_tilt_deg <= 10,
                     "camera tilt must be in [0, 10] degrees, got ", camera_tilt_deg);
  GRASPKIT_CHECK_ARG(std::isfinite(opening_margin_m) && opening_margin_m >= 0 && opening_margin_m <= 0.05,
                     "opening margin must be in [0, 0.05] m, got ", opening_margin_m);
  GRASPKIT_CHECK_ARG(std::isfinite(min_width_m) && min_width_m >= 0 && min_width_m <= 0.05,
                     "least width must be in [0, 0.05] m, got ", min_width_m);
  if (HighFidelity(*this)) {
    std::string with_model;
    for (const std::string& o : BuiltinObjectNames())
      if (HasHighFidelityModel(o)) with_model += (with_model.empty() ? "" : ", ") + o;
    std::set<std::string> seen;
    for (const std::string& o : objects) {
      GRASPKIT_CHECK_ARG(HasHighFidelityModel(o), "object '", o,
                         "' has no YCB model for the high-fidelity scene (those with one: ", with_model, ")");
      GRASPKIT_CHECK_ARG(seen.insert(o).second, "object '", o,
                         "' is listed twice (a YCB model is placed at most once a scene)");
    }
  }
  scene.Validate();
  trial.Validate();
  GRASPKIT_CHECK_ARG(max_objects >= 1, "objects a scene must be >= 1, got ", max_objects);
  if (HighFidelity(*this)) {
    GRASPKIT_CHECK_ARG(max_objects <= static_cast<int>(objects.size()), "objects a scene must be at most ",
                       objects.size(), " with the YCB models (each placed at most once a scene), got ",
                       max_objects);
  }
  const int fit = SynthMaxObjectsThatFit(*this);
  GRASPKIT_CHECK_ARG(max_objects <= fit, "objects a scene must be at most ", fit, ", got ", max_objects,
                     ": no more of ", objects.size() == 1 ? objects[0] : std::string("these objects"),
                     " fit in the ", 2 * area_half_m.x(), " x ", 2 * area_half_m.y(),
                     " m placement area with ", clearance_m, " m between them");
}

int SynthMaxObjectsThatFit(const SynthParams& p) {
  GRASPKIT_CHECK_ARG(!p.objects.empty(), "synth needs at least one object");
  std::map<std::string, Footprint> footprint;
  for (const std::string& name : p.objects) {
    BuiltinObject(name);  // names an unknown one before any model is built
    if (!footprint.count(name)) footprint.emplace(name, FootprintFor(p, name));
  }
  // A YCB model appears once a scene (its MJCF names are its own).
  const int most = HighFidelity(p) ? static_cast<int>(p.objects.size()) : 254;
  // k fits when the sampler finds room for every object of at least 9 in 10 random scenes of k
  // objects drawn as synth draws them (largest placed first); a scene that finds none for one
  // leaves it out.
  constexpr int kDraws = 50, kMaxLabels = 254;
  int fits = 0;
  for (int k = 1; k <= std::min(kMaxLabels, most); ++k) {
    int ok = 0;
    for (int a = 0; a < kDraws; ++a) {
      Rng rng(static_cast<std::uint32_t>(a), static_cast<std::uint32_t>(k), kFitCheck);
      const std::vector<std::string> names = DrawNames(p.objects, k, rng);
      std::vector<Footprint> fs;
      for (const std::string& n : names) fs.push_back(footprint.at(n));
      std::vector<Footprint> ordered;
      for (int o : LargestFirst(fs, names)) ordered.push_back(fs[o]);
      const auto poses = PlaceFootprints(ordered, p.area_half_m, p.clearance_m, rng);
      ok += std::all_of(poses.begin(), poses.end(), [](const auto& q) { return q.has_value(); });
    }
    if (10 * ok < 9 * kDraws) break;
    fits = k;
  }
  return fits;
}

std::vector<Grasp> SynthScene::positives() const {
  std::vector<Grasp> out;
  for (const SynthCandidate& c : candidates)
    if (c.outcome == TrialOutcome::kSuccess) out.push_back(c.grasp);
  return out;
}

std::vector<Grasp> SynthScene::negatives() const {
  std::vector<Grasp> out;
  for (const SynthCandidate& c : candidates)
    if (c.outcome == TrialOutcome::kMissed || c.outcome == TrialOutcome::kDropped) out.push_back(c.grasp);
  return out;
}

double SynthSummary::success_rate() const {
  const int n = positive + negative;
  return n > 0 ? static_cast<double>(positive) / n : 0.0;
}

namespace {

// Scene `index` as drawn: the cell, and each placed object's built-in name (the cell's names
// carry a suffix on repeats).
struct DrawnScene {
  SceneParams cell;
  std::vector<std::string> names;
  int drawn = 0;
};

DrawnScene DrawScene(const SynthParams& p, int index) {
  GRASPKIT_CHECK_ARG(index >= 0 && index < p.scenes, "scene index ", index, " out of range [0, ", p.scenes,
                     ")");
  const auto i = static_cast<std::uint32_t>(index);
  DrawnScene out;
  SceneParams& cell = out.cell;
  cell = p.scene;
  cell.objects.clear();

  // The camera, colours and lights.
  Rng looks(p.seed, i, kLooks);
  cell.camera_offset_m += Vector2d(looks.Symmetric(p.camera_shift_m), looks.Symmetric(p.camera_shift_m));
  cell.camera_height_m += looks.Symmetric(p.camera_shift_m);
  const double tilt = DegToRad(p.camera_tilt_deg);
  cell.camera_rpy_rad += Vector3d(looks.Symmetric(tilt), looks.Symmetric(tilt), looks.Symmetric(tilt));
  if (p.vary_colours) {
    const double grey = looks.Uniform(0.55, 0.9);
    cell.platform.rgba = {grey + looks.Symmetric(0.05), grey + looks.Symmetric(0.05),
                          grey + looks.Symmetric(0.05), 1.0};
    cell.lighting.p_PL = Vector3d(looks.Symmetric(0.4), looks.Symmetric(0.4), looks.Uniform(1.0, 2.0));
    cell.lighting.diffuse = looks.Uniform(0.2, 0.5);
    cell.lighting.headlight_ambient = looks.Uniform(0.15, 0.4);
    cell.lighting.headlight_diffuse = looks.Uniform(0.15, 0.4);
  }

  // The objects, largest first onto free places.
  Rng draw(p.seed, i, kObjects);
  const std::vector<std::string> names = DrawNames(p.objects, 1 + draw.Index(p.max_objects), draw);
  std::vector<ObjectModel> models;
  std::vector<Footprint> fps;
  for (const std::string& n : names) {
    models.push_back(BuiltinObject(n));
    if (p.vary_colours) VaryColours(models.back(), looks);
    fps.push_back(HighFidelity(p) ? FootprintFor(p, n) : FootprintOf(models.back()));
  }
  const std::vector<int> order = LargestFirst(fps, names);
  std::vector<Footprint> ordered;
  for (int o : order) ordered.push_back(fps[o]);
  Rng place(p.seed, i, kPlacement);
  const auto poses = PlaceFootprints(ordered, p.area_half_m, p.clearance_m, place);
  std::map<std::string, int> copies;
  for (size_t j = 0; j < order.size(); ++j) {
    if (!poses[j]) continue;
    ObjectPlacement pl;
    pl.model = models[order[j]];
    const int copy = ++copies[pl.model.name];
    if (copy > 1) pl.model.name += "_n" + std::to_string(copy);
    pl.x_m = poses[j]->x_m;
    pl.y_m = poses[j]->y_m;
    pl.yaw_rad = poses[j]->yaw_rad;
    cell.objects.push_back(pl);
    out.names.push_back(names[order[j]]);
  }
  out.drawn = static_cast<int>(names.size());
  return out;
}

}  // namespace

SceneParams SynthSceneParams(const SynthParams& p, int index) {
  p.Validate();
  return DrawScene(p, index).cell;
}

namespace {

// GenerateSynthScene without checking the parameters again (RunSynth checks them once).
SynthScene Generate(const SynthParams& p, int index) {
  const auto wall0 = std::chrono::steady_clock::now();
  SynthScene out;
  out.index = index;
  out.id = p.first_id + index;
  const DrawnScene drawn = DrawScene(p, index);
  out.scene = drawn.cell;
  out.drawn_objects = drawn.drawn;
  const SceneParams& cell = out.scene;
  auto settled = [&] {
    auto s = std::make_unique<Scene>(cell);
    s->Settle(p.settle_s);
    return s;
  };
  double max_opening_m = 0;  // the cell's gripper: the 2F-85 opens 85 mm
  {
    std::unique_ptr<Scene> scene = settled();
    max_opening_m = scene->max_opening_m();
    Renderer renderer(*scene);
    out.frame = renderer.Render(*scene);
    out.camera = scene->camera();
    out.X_BC = scene->X_BC();
  }
  const LabelImage L(out.frame);
  GraspTrialParams trial = p.trial;
  trial.lift = true;
  for (int k = 0; k < static_cast<int>(cell.objects.size()); ++k) {
    ObjectLabels labels = LabelObject(p, cell, max_opening_m, L, k, drawn.names[k]);
    out.objects.push_back(labels.object);
    for (const auto& [g, width_m] : labels.grasps) {
      SynthCandidate c;
      c.object = k;
      c.grasp = g;
      c.width_m = width_m;
      GripperPose pose;
      try {
        pose = GraspToBase(g, out.frame.depth_view(), out.camera, out.X_BC);
      } catch (const DataError&) {
        ++out.no_depth;
        continue;
      }
      std::unique_ptr<Scene> scene = settled();  // every grasp from the rendered state
      const GraspTrialResult r = RunGraspTrial(*scene, k, pose, trial);
      c.outcome = r.outcome;
      c.message = r.message;
      out.candidates.push_back(c);
    }
  }
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return out;
}

}  // namespace

SynthScene GenerateSynthScene(const SynthParams& p, int index) {
  p.Validate();
  return Generate(p, index);
}

std::string SynthSampleName(int id) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "pcd%04d", id);
  return buf;
}

std::vector<fs::path> WriteSynthScene(const fs::path& dir, const SynthScene& s) {
  const std::string name = SynthSampleName(s.id);
  cv::Mat mask = LabelImageOf(s.frame);
  mask.setTo(0, mask == 255);  // the robot is background here
  nlohmann::json objects = nlohmann::json::array();
  for (const SynthObject& o : s.objects) {
    objects.push_back({{"label", o.label},
                       {"name", o.name},
                       {"box",
                        {{"x", o.box.x},
                         {"y", o.box.y},
                         {"w", o.box.w},
                         {"h", o.box.h},
                         {"theta_deg", RadToDeg(o.box.theta)}}},
                       {"area_px", o.area_px}});
  }
  const nlohmann::json boxes = {{"objects", objects}};
  std::vector<fs::path> written;
  auto path = [&](const char* suffix) {
    written.push_back(dir / (name + suffix));
    return written.back();
  };
  WriteImageAtomic(path("d.tiff"), DepthImageOf(s.frame));
  WriteImageAtomic(path("mask.png"), mask);
  WriteFileAtomic(path("cpos.txt"), LabelText(s.positives()));
  WriteFileAtomic(path("cneg.txt"), LabelText(s.negatives()));
  WriteFileAtomic(path("boxes.json"), boxes.dump(2) + "\n");
  WriteFileAtomic(path("camera.json"), IntrinsicsToJson(s.camera).dump(2) + "\n");
  WriteFileAtomic(path("X_BC.json"), HandEyeToJson(s.X_BC).dump(2) + "\n");
  WriteImageAtomic(path("r.png"), BgrImageOf(s.frame));  // last: it makes the sample
  return written;
}

SynthSummary RunSynth(const SynthParams& params, const fs::path& dir, const SynthProgress& progress) {
  params.Validate();
  std::error_code ec;
  if (fs::exists(dir, ec)) {
    GRASPKIT_CHECK_DATA(fs::is_directory(dir, ec), "cannot write the synthetic set into ", dir.string(),
                        ": it is not a folder");
    GRASPKIT_CHECK_DATA(fs::directory_iterator(dir, ec) == fs::directory_iterator(),
                        "cannot write the synthetic set into ", dir.string(),
                        ": the folder is not empty (synth writes only into a new or empty folder)");
  }
  PrepareOutputFolder("the synthetic set's folder", dir);

  const auto wall0 = std::chrono::steady_clock::now();
  SynthSummary summary;
  summary.first_id = params.first_id;
  summary.last_id = params.first_id + params.scenes - 1;
  std::mutex mutex;
  std::atomic<int> next{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  int error_index = params.scenes;
  int done = 0;
  auto worker = [&] {
    for (int i; !failed && (i = next++) < params.scenes;) {
      try {
        SynthScene s = Generate(params, i);
        WriteSynthScene(dir, s);
        std::lock_guard<std::mutex> lock(mutex);
        ++summary.scenes;
        summary.objects += static_cast<int>(s.objects.size());
        summary.dropped_objects += s.drawn_objects - static_cast<int>(s.objects.size());
        summary.no_depth += s.no_depth;
        for (const SynthCandidate& c : s.candidates) {
          if (c.outcome == TrialOutcome::kUnreachable) {
            ++summary.unreachable;
            continue;
          }
          const bool ok = c.outcome == TrialOutcome::kSuccess;
          (ok ? summary.positive : summary.negative) += 1;
          SynthTally& t = summary.per_object[s.objects[c.object].name];
          ++t.candidates;
          t.positive += ok;
        }
        ++done;
        summary.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
        if (progress) progress(done, params.scenes, summary);
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(mutex);
        failed = true;
        // The error of the first scene that failed, whatever the threads' timing.
        if (i < error_index) {
          error_index = i;
          const std::string where = SynthSampleName(params.first_id + i) + ": ";
          if (dynamic_cast<const std::invalid_argument*>(&e)) {
            error = std::make_exception_ptr(std::invalid_argument(where + e.what()));
          } else {
            error = std::make_exception_ptr(DataError(where + e.what()));
          }
        }
      }
    }
  };
  const int threads = std::min(params.jobs, params.scenes);
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  if (error) std::rethrow_exception(error);
  summary.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return summary;
}

}  // namespace graspkit::sim
