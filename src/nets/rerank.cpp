#include "graspkit/nets/rerank.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <numeric>
#include <optional>
#include <utility>

#include "graspkit/config/strict_json.h"
#include "graspkit/core/angles.h"
#include "graspkit/core/error.h"
#include "graspkit/core/file_io.h"
#include "graspkit/core/rectangle_metric.h"
#include "graspkit/core/rotated_box.h"
#include "graspkit/core/rotated_iou.h"
#include "graspkit/nets/cornell_images.h"

namespace graspkit::nets {

namespace {

constexpr const char* kFormat = "graspkit-reranker";
constexpr int kVersion = 1;

// Mean object probability over a 3×3 neighbourhood of (x, y) (0 outside the image).
double ProbabilityAt(const cv::Mat& p, double x, double y) {
  const int cx = static_cast<int>(std::lround(x)), cy = static_cast<int>(std::lround(y));
  double sum = 0;
  int n = 0;
  for (int dy = -1; dy <= 1; ++dy) {
    for (int dx = -1; dx <= 1; ++dx) {
      const int u = cx + dx, v = cy + dy;
      ++n;
      if (u >= 0 && v >= 0 && u < p.cols && v < p.rows) sum += p.at<float>(v, u);
    }
  }
  return sum / n;
}

// Mean probability at the points centre + a·opening + b·jaw for the given (a, b) in units of w, h.
double MeanProbability(const cv::Mat& p, const Grasp& g, const std::vector<std::pair<double, double>>& ab) {
  const Eigen::Vector2d o = g.OpeningDirection();
  const Eigen::Vector2d j(-o.y(), o.x());
  double sum = 0;
  for (const auto& [a, b] : ab) {
    const Eigen::Vector2d q = Eigen::Vector2d(g.x, g.y) + a * g.w * o + b * g.h * j;
    sum += ProbabilityAt(p, q.x(), q.y());
  }
  return ab.empty() ? 0.0 : sum / ab.size();
}

// How far the object (probability ≥ 0.5) reaches from the centre along the opening, both ways,
// in units of w (each way at most 1.5 w).
double ObjectExtentAlongOpening(const cv::Mat& p, const Grasp& g) {
  const Eigen::Vector2d o = g.OpeningDirection();
  const double w = std::max(g.w, 1.0);
  double total = 0;
  for (const double sign : {-1.0, 1.0}) {
    double t = 0;
    for (; t < 1.5 * w; t += 1.0) {
      const Eigen::Vector2d q = Eigen::Vector2d(g.x, g.y) + sign * t * o;
      const int u = static_cast<int>(std::lround(q.x())), v = static_cast<int>(std::lround(q.y()));
      if (u < 0 || v < 0 || u >= p.cols || v >= p.rows || p.at<float>(v, u) < 0.5f) break;
    }
    total += t;
  }
  return total / w;
}

double Median(std::vector<double> v) {
  if (v.empty()) return 1.0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

std::vector<std::pair<double, double>> Grid(const std::vector<double>& as, const std::vector<double>& bs) {
  std::vector<std::pair<double, double>> out;
  for (double a : as) {
    for (double b : bs) out.emplace_back(a, b);
  }
  return out;
}

}  // namespace

const std::vector<std::string>& RerankFeatureNames() {
  static const std::vector<std::string> names = {
      "score",       "log_score",    "score_ratio", "rank",        "log_w",        "log_h",
      "log_aspect",  "log_w_rel",    "log_h_rel",   "vote_iou",    "vote_centre",  "vote_angle",
      "vote_size",   "centroid_dist", "has_mask",   "p_centre",    "p_opening",    "p_tips",
      "p_box",       "extent",       "has_box",     "in_box",      "box_angle_cos", "log_w_box"};
  return names;
}

std::vector<std::vector<double>> RerankFeatures(const DetectionOutput& d, int candidates) {
  GRASPKIT_CHECK_ARG(candidates >= 1, "rerank candidates must be >= 1, got ", candidates);
  const std::vector<Grasp>& all = d.grasps;
  const int n = std::min<int>(candidates, static_cast<int>(all.size()));
  std::vector<std::vector<double>> out;
  if (n == 0) return out;
  double score_sum = 0;
  Eigen::Vector2d centroid(0, 0);
  for (const Grasp& g : all) {
    const double s = std::max(g.score, 0.0);
    score_sum += s;
    centroid += s * Eigen::Vector2d(g.x, g.y);
  }
  if (score_sum > 0) {
    centroid /= score_sum;
  } else {
    centroid = Eigen::Vector2d(all.front().x, all.front().y);
    score_sum = 1.0;
  }
  std::vector<double> ws, hs;
  for (int i = 0; i < n; ++i) {
    ws.push_back(std::max(all[i].w, 1.0));
    hs.push_back(std::max(all[i].h, 1.0));
  }
  const double median_w = Median(ws), median_h = Median(hs);
  const cv::Mat& p = d.object_probability;
  const bool has_mask = !p.empty() && p.type() == CV_32FC1;
  const auto opening = Grid({-0.4, -0.3, -0.2, -0.1, 0.0, 0.1, 0.2, 0.3, 0.4}, {0.0});
  const auto tips = Grid({-0.6, -0.5, 0.5, 0.6}, {-0.3, 0.0, 0.3});
  const auto box_grid = Grid({-0.4, -0.2, 0.0, 0.2, 0.4}, {-0.4, -0.2, 0.0, 0.2, 0.4});
  const double top_score = std::max(all.front().score, 1e-9);
  for (int i = 0; i < n; ++i) {
    const Grasp& g = all[i];
    const double w = std::max(g.w, 1.0), h = std::max(g.h, 1.0);
    double vote_iou = 0, vote_centre = 0, vote_angle = 0, size_num = 0, size_den = 0;
    const double sigma = std::max(0.25 * w, 2.0);
    for (size_t k = 0; k < all.size(); ++k) {
      if (static_cast<int>(k) == i) continue;
      const Grasp& o = all[k];
      const double s = std::max(o.score, 0.0);
      const double d2 = (o.x - g.x) * (o.x - g.x) + (o.y - g.y) * (o.y - g.y);
      const double near = std::exp(-d2 / (2 * sigma * sigma));
      vote_iou += s * RotatedIoU(g, o);
      vote_centre += s * near;
      vote_angle += s * near * std::cos(2 * GraspAngleDistance(g.theta, o.theta));
      size_num += s * near * std::abs(std::log(std::max(o.w, 1.0) / w));
      size_den += s * near;
    }
    std::vector<double> f = {
        g.score,
        std::log(std::max(g.score, 1e-4)),
        g.score / top_score,
        n > 1 ? static_cast<double>(i) / (n - 1) : 0.0,
        std::log(w / 40.0),
        std::log(h / 20.0),
        std::log(w / h),
        std::log(w / median_w),
        std::log(h / median_h),
        vote_iou / score_sum,
        vote_centre / score_sum,
        vote_angle / score_sum,
        size_den > 0 ? size_num / size_den : 0.0,
        (Eigen::Vector2d(g.x, g.y) - centroid).norm() / w,
    };
    if (has_mask) {
      f.insert(f.end(), {1.0, ProbabilityAt(p, g.x, g.y), MeanProbability(p, g, opening), MeanProbability(p, g, tips),
                         MeanProbability(p, g, box_grid), ObjectExtentAlongOpening(p, g)});
    } else {
      f.insert(f.end(), {0.0, 0.0, 0.0, 0.0, 0.0, 0.0});
    }
    const RotatedBox* box = nullptr;
    for (const RotatedBox& b : d.object_boxes) {
      if (b.IsFinite() && b.Contains(g.x, g.y)) {
        box = &b;
        break;
      }
    }
    if (box) {
      const double closing = DegToRad(FineAngleDeg(*box));
      const double short_side = std::max(std::min(box->w, box->h), 1.0);
      f.insert(f.end(), {1.0, 1.0, std::cos(2 * GraspAngleDistance(g.theta, closing)), std::log(w / short_side)});
    } else {
      f.insert(f.end(), {d.object_boxes.empty() ? 0.0 : 1.0, 0.0, 0.0, 0.0});
    }
    for (double& v : f) {
      if (!std::isfinite(v)) v = 0.0;  // a degenerate grasp describes nothing
    }
    out.push_back(std::move(f));
  }
  return out;
}

void RerankFitParams::Validate() const {
  GRASPKIT_CHECK_ARG(candidates >= 2 && candidates <= 100, "rerank candidates must be in [2, 100], got ", candidates);
  GRASPKIT_CHECK_ARG(jaccard > 0 && jaccard < 1, "rerank jaccard must be in (0, 1), got ", jaccard);
  GRASPKIT_CHECK_ARG(l2 >= 0 && std::isfinite(l2), "rerank l2 must be >= 0, got ", l2);
  GRASPKIT_CHECK_ARG(iterations >= 1, "rerank iterations must be >= 1, got ", iterations);
  GRASPKIT_CHECK_ARG(learning_rate > 0 && std::isfinite(learning_rate), "rerank learning_rate must be > 0, got ",
                     learning_rate);
}

double Reranker::Score(const std::vector<double>& features) const {
  double z = 0;
  const size_t n = std::min(features.size(), weights.size());
  for (size_t k = 0; k < n; ++k) z += weights[k] * (features[k] - mean[k]) / scale[k];
  return z;
}

DetectionOutput Reranker::Apply(DetectionOutput detection) const {
  const std::vector<std::vector<double>> f = RerankFeatures(detection, candidates);
  const int n = static_cast<int>(f.size());
  if (n < 2) return detection;
  std::vector<double> z(n);
  for (int i = 0; i < n; ++i) z[i] = Score(f[i]);
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&z](int a, int b) { return z[a] > z[b]; });
  std::vector<double> scores(n);
  for (int i = 0; i < n; ++i) scores[i] = detection.grasps[i].score;
  std::sort(scores.begin(), scores.end(), std::greater<>());
  std::vector<Grasp> top(n);
  for (int i = 0; i < n; ++i) {
    top[i] = detection.grasps[order[i]];
    top[i].score = scores[i];
  }
  std::copy(top.begin(), top.end(), detection.grasps.begin());
  return detection;
}

nlohmann::json Reranker::ToJson() const {
  return {{"format", kFormat}, {"version", kVersion},     {"candidates", candidates}, {"features", RerankFeatureNames()},
          {"mean", mean},      {"scale", scale},          {"weights", weights},       {"fit", fit}};
}

Reranker Reranker::FromJson(const nlohmann::json& j, const std::string& source) {
  GRASPKIT_CHECK_DATA(j.is_object() && j.contains("format") && j.at("format") == kFormat, source,
                      ": not a graspkit reranker (format \"", kFormat, "\")");
  GRASPKIT_CHECK_DATA(j.contains("version") && j.at("version") == kVersion, source, ": reranker version ",
                      config::Summarize(j.value("version", nlohmann::json())), ", this build reads ", kVersion);
  GRASPKIT_CHECK_DATA(j.contains("features") && j.at("features") == nlohmann::json(RerankFeatureNames()), source,
                      ": the reranker's feature list is not this build's (", config::Summarize(j.value("features", nlohmann::json())),
                      ")");
  Reranker r;
  for (const auto& [key, value] : j.items()) {
    static const std::vector<std::string> known = {"format", "version", "candidates", "features",
                                                   "mean",   "scale",   "weights",    "fit"};
    GRASPKIT_CHECK_DATA(std::find(known.begin(), known.end(), key) != known.end(), source, ": unknown key \"", key,
                        "\" in a reranker");
  }
  GRASPKIT_CHECK_DATA(j.contains("candidates"), source, ": the reranker has no \"candidates\"");
  r.candidates = config::AsInt(j.at("candidates"), source + ": candidates");
  GRASPKIT_CHECK_DATA(r.candidates >= 2 && r.candidates <= 100, source, ": candidates must be in [2, 100], got ",
                      r.candidates);
  const size_t f = RerankFeatureNames().size();
  for (auto [key, dst] : {std::pair<const char*, std::vector<double>*>{"mean", &r.mean}, {"scale", &r.scale},
                          {"weights", &r.weights}}) {
    GRASPKIT_CHECK_DATA(j.contains(key) && j.at(key).is_array() && j.at(key).size() == f, source, ": ", key,
                        " must be an array of ", f, " numbers");
    for (size_t k = 0; k < f; ++k) {
      const double v = config::AsNumber(j.at(key)[k], source + ": " + key + "[" + std::to_string(k) + "]");
      GRASPKIT_CHECK_DATA(std::isfinite(v), source, ": ", key, "[", k, "] is not finite");
      dst->push_back(v);
    }
  }
  for (size_t k = 0; k < f; ++k) {
    GRASPKIT_CHECK_DATA(r.scale[k] > 0, source, ": scale[", k, "] must be > 0, got ", r.scale[k]);
  }
  r.fit = j.value("fit", nlohmann::json::object());
  return r;
}

std::vector<RerankExample> CollectRerankExamples(GraspDetector& detector, const std::vector<LabeledImage>& images,
                                                 const RerankFitParams& params,
                                                 const std::function<void(int, int)>& progress) {
  params.Validate();
  std::vector<RerankExample> out;
  const int total = static_cast<int>(images.size());
  for (int i = 0; i < total; ++i) {
    const LabeledImage& image = images[i];
    if (!image.grasps.empty()) {
      const DetectionOutput d = detector.DetectAll(PixelsOf(image), nullptr);
      RerankExample e;
      e.features = RerankFeatures(d, params.candidates);
      for (size_t k = 0; k < e.features.size(); ++k) {
        e.correct.push_back(IsCorrectAt(BestMatchingIoU(d.grasps[k], image.grasps), params.jaccard));
      }
      out.push_back(std::move(e));
    }
    if (progress) progress(i + 1, total);
  }
  return out;
}

Reranker FitReranker(const std::vector<RerankExample>& examples, const RerankFitParams& params) {
  params.Validate();
  const size_t nf = RerankFeatureNames().size();
  Reranker r;
  r.candidates = params.candidates;
  // Standardisation over every candidate row.
  r.mean.assign(nf, 0.0);
  r.scale.assign(nf, 0.0);
  size_t rows = 0;
  for (const RerankExample& e : examples) {
    for (const auto& f : e.features) {
      GRASPKIT_CHECK_ARG(f.size() == nf, "rerank example row has ", f.size(), " features, expected ", nf);
      for (size_t k = 0; k < nf; ++k) r.mean[k] += f[k];
      ++rows;
    }
  }
  GRASPKIT_CHECK_DATA(rows > 0, "rerank fit: no candidates to fit on (the detector found no grasp on any image)");
  for (double& m : r.mean) m /= rows;
  for (const RerankExample& e : examples) {
    for (const auto& f : e.features) {
      for (size_t k = 0; k < nf; ++k) r.scale[k] += (f[k] - r.mean[k]) * (f[k] - r.mean[k]);
    }
  }
  for (double& s : r.scale) {
    s = std::sqrt(s / rows);
    if (!(s > 1e-9)) s = 1.0;  // a constant feature: its weight has nothing to act on
  }
  // The informative images, standardised.
  std::vector<std::vector<std::vector<double>>> x;
  std::vector<std::vector<bool>> y;
  int with_correct = 0, top1_before = 0;
  for (const RerankExample& e : examples) {
    const int correct = static_cast<int>(std::count(e.correct.begin(), e.correct.end(), true));
    if (correct > 0) ++with_correct;
    if (!e.correct.empty() && e.correct.front()) ++top1_before;
    if (correct == 0 || correct == static_cast<int>(e.correct.size())) continue;
    std::vector<std::vector<double>> xs;
    for (const auto& f : e.features) {
      std::vector<double> s(nf);
      for (size_t k = 0; k < nf; ++k) s[k] = (f[k] - r.mean[k]) / r.scale[k];
      xs.push_back(std::move(s));
    }
    x.push_back(std::move(xs));
    y.push_back(e.correct);
  }
  GRASPKIT_CHECK_DATA(!x.empty(), "rerank fit: no training image has both a correct and a wrong candidate among its ",
                      params.candidates, " best; nothing to learn the order from");
  // Listwise loss: −log Σ_correct softmax(z); gradient (p − q)·x, q the softmax restricted to
  // the correct candidates. Adam, full batch, from zero (= the detector's order at ties).
  std::vector<double> w(nf, 0.0), m(nf, 0.0), v(nf, 0.0), grad(nf);
  const double b1 = 0.9, b2 = 0.999, eps = 1e-8;
  double loss = 0;
  for (int it = 1; it <= params.iterations; ++it) {
    std::fill(grad.begin(), grad.end(), 0.0);
    loss = 0;
    for (size_t i = 0; i < x.size(); ++i) {
      const auto& xs = x[i];
      std::vector<double> z(xs.size());
      double zmax = -1e300;
      for (size_t c = 0; c < xs.size(); ++c) {
        z[c] = std::inner_product(w.begin(), w.end(), xs[c].begin(), 0.0);
        zmax = std::max(zmax, z[c]);
      }
      double all = 0, good = 0;
      for (size_t c = 0; c < xs.size(); ++c) {
        z[c] = std::exp(z[c] - zmax);
        all += z[c];
        if (y[i][c]) good += z[c];
      }
      loss += std::log(all) - std::log(good);
      for (size_t c = 0; c < xs.size(); ++c) {
        const double g = z[c] / all - (y[i][c] ? z[c] / good : 0.0);
        for (size_t k = 0; k < nf; ++k) grad[k] += g * xs[c][k];
      }
    }
    loss /= x.size();
    for (size_t k = 0; k < nf; ++k) {
      const double g = grad[k] / x.size() + params.l2 * w[k];
      m[k] = b1 * m[k] + (1 - b1) * g;
      v[k] = b2 * v[k] + (1 - b2) * g * g;
      const double mh = m[k] / (1 - std::pow(b1, it)), vh = v[k] / (1 - std::pow(b2, it));
      w[k] -= params.learning_rate * mh / (std::sqrt(vh) + eps);
    }
  }
  r.weights = w;
  int top1_after = 0;
  for (const RerankExample& e : examples) {
    if (e.features.empty()) continue;
    size_t best = 0;
    double zbest = r.Score(e.features[0]);
    for (size_t c = 1; c < e.features.size(); ++c) {
      const double z = r.Score(e.features[c]);
      if (z > zbest) {
        zbest = z;
        best = c;
      }
    }
    if (e.correct[best]) ++top1_after;
  }
  const double n = static_cast<double>(examples.size());
  r.fit = {{"images", examples.size()},
           {"informative_images", x.size()},
           {"candidates", params.candidates},
           {"jaccard", params.jaccard},
           {"l2", params.l2},
           {"iterations", params.iterations},
           {"loss", loss},
           {"top1_before", top1_before / n},
           {"top1_after", top1_after / n},
           {"any_correct", with_correct / n}};
  return r;
}

void WriteReranker(const std::filesystem::path& file, const Reranker& reranker) {
  WriteFileAtomic(file, reranker.ToJson().dump(2) + "\n");
}

Reranker ReadReranker(const std::filesystem::path& file) {
  return Reranker::FromJson(config::ParseJson(ReadFileToString(file), file.string()), file.string());
}

Reranker FitFoldReranker(const FoldFit& fit, const RerankFitParams& params, RerankFitSource source,
                         const InferenceOptions& options, const std::function<void(int, int)>& progress) {
  std::vector<RerankExample> examples;
  size_t images = 0;
  if (source == RerankFitSource::kOtherFolds) {
    GRASPKIT_CHECK_DATA(!fit.other_folds.empty(), "rerank fit on other folds: fold ", fit.fold,
                        " has no other finished fold to fit on");
    for (const auto& [checkpoint, test] : fit.other_folds) {
      const auto other = CreateInferenceDetector(checkpoint, options);
      std::vector<RerankExample> more = CollectRerankExamples(*other, test, params, progress);
      examples.insert(examples.end(), std::make_move_iterator(more.begin()), std::make_move_iterator(more.end()));
      images += test.size();
    }
  } else {
    GRASPKIT_CHECK_ARG(fit.detector != nullptr, "the fold's reranker needs the fold's detector");
    examples = CollectRerankExamples(*fit.detector, fit.train, params, progress);
    images = fit.train.size();
  }
  Reranker reranker = FitReranker(examples, params);
  reranker.fit["fit_on"] = source == RerankFitSource::kOtherFolds ? "other-folds" : "train";
  reranker.fit["fit_images"] = images;
  WriteReranker(fit.dir / ("fold" + std::to_string(fit.fold) + ".rerank.json"), reranker);
  return reranker;
}

GraspChooser WithReranker(Reranker reranker, GraspChooser choose) {
  return [reranker = std::move(reranker), choose = std::move(choose)](const DetectionOutput& d,
                                                                      const cv::Mat& bgr) -> std::optional<Grasp> {
    const DetectionOutput ranked = reranker.Apply(d);
    if (choose) return choose(ranked, bgr);
    if (ranked.grasps.empty()) return std::nullopt;
    return ranked.grasps.front();
  };
}

}  // namespace graspkit::nets
