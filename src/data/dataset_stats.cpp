#include "graspkit/data/dataset_stats.h"

#include <nlohmann/json.hpp>

#include "graspkit/core/angles.h"
#include "graspkit/core/error.h"
#include "graspkit/core/text.h"

namespace graspkit {

CornellStats ComputeCornellStats(const std::vector<CornellSample>& samples) {
  CornellStats stats;
  std::vector<double> per_image, w, h, theta;
  for (const CornellSample& s : samples) {
    const CornellLabels labels = LoadLabels(s);
    stats.positive += static_cast<long>(labels.positive.size());
    stats.negative += static_cast<long>(labels.negative.size());
    stats.skipped_nan += labels.skipped_nan;
    stats.with_depth += s.depth.empty() ? 0 : 1;
    per_image.push_back(static_cast<double>(labels.positive.size()));
    for (const Grasp& g : labels.positive) {
      w.push_back(g.w);
      h.push_back(g.h);
      theta.push_back(RadToDeg(g.theta));
    }
  }
  stats.images = static_cast<long>(samples.size());
  stats.positives_per_image = Summarize(per_image);
  stats.w_px = Summarize(w);
  stats.h_px = Summarize(h);
  stats.theta_deg = Summarize(theta);
  return stats;
}

std::string FormatCornellStats(const CornellStats& st) {
  std::string out;
  Appendf(&out, "%-22s %ld (%ld with depth)\n", "images", st.images, st.with_depth);
  Appendf(&out, "%-22s %ld\n%-22s %ld\n%-22s %ld\n", "positive rectangles", st.positive,
          "negative rectangles", st.negative, "skipped (NaN corners)", st.skipped_nan);
  Appendf(&out, "%-22s %8s %8s %8s\n", "", "min", "mean", "max");
  const auto row = [&](const char* name, const SampleSummary& s) {
    Appendf(&out, "%-22s %8.1f %8.1f %8.1f\n", name, s.min, s.mean, s.max);
  };
  row("positives per image", st.positives_per_image);
  row("w (opening) px", st.w_px);
  row("h (jaw) px", st.h_px);
  row("theta deg", st.theta_deg);
  return out;
}

nlohmann::json CornellStatsToJson(const CornellStats& st) {
  const auto range = [](const SampleSummary& s) -> nlohmann::json {
    if (s.count == 0) return {{"min", nullptr}, {"mean", nullptr}, {"max", nullptr}};
    return {{"min", s.min}, {"mean", s.mean}, {"max", s.max}};
  };
  return {{"images", st.images},
          {"with_depth", st.with_depth},
          {"positive", st.positive},
          {"negative", st.negative},
          {"skipped_nan", st.skipped_nan},
          {"per_image", range(st.positives_per_image)},
          {"w_px", range(st.w_px)},
          {"h_px", range(st.h_px)},
          {"theta_deg", range(st.theta_deg)}};
}

std::map<std::string, std::vector<Grasp>> LabelsAsPredictions(const std::vector<CornellSample>& samples,
                                                              double dx_px, double dy_px) {
  std::map<std::string, std::vector<Grasp>> out;
  for (const CornellSample& s : samples) {
    std::vector<Grasp>& list = out[s.name];
    for (Grasp g : LoadLabels(s).positive) list.push_back({g.x + dx_px, g.y + dy_px, g.w, g.h, g.theta});
  }
  return out;
}

RectangleMetricAccumulator ScorePredictions(const std::map<std::string, std::vector<Grasp>>& predictions,
                                            const std::vector<CornellSample>& samples,
                                            const std::string& what) {
  std::map<std::string, const CornellSample*> by_name;
  for (const CornellSample& s : samples) {
    const auto [it, inserted] = by_name.emplace(s.name, &s);
    GRASPKIT_CHECK_DATA(inserted, "image id ", s.name, " appears twice: ", it->second->rgb.string(), " and ",
                        s.rgb.string());
  }
  for (const auto& [name, grasps] : predictions) {
    GRASPKIT_CHECK_DATA(by_name.count(name) != 0, what, ": sample \"", EscapeForMessage(name),
                        "\" is not in the data");
  }
  RectangleMetricAccumulator acc;
  for (const auto& [name, sample] : by_name) {
    const auto it = predictions.find(name);
    acc.AddTop1(it == predictions.end() ? nullptr : &it->second, LoadLabels(*sample).positive);
  }
  return acc;
}

nlohmann::json ScoreReportJson(const RectangleMetricAccumulator& acc) {
  return {{"images", acc.images()},
          {"accuracy", acc.AccuracyTable()},
          {"unpredicted", acc.unpredicted()},
          {"skipped_no_ground_truth", acc.no_ground_truth()}};
}

std::string FormatScoreReport(const RectangleMetricAccumulator& acc) {
  std::string text;
  Appendf(&text, "images scored: %d (%d of them without a prediction, counted wrong; %d without ground truth, skipped)\n",
          acc.images(), acc.unpredicted(), acc.no_ground_truth());
  Appendf(&text, "%-10s %s\n", "Jaccard >", "top-1 accuracy (|dtheta| < 30 deg)");
  for (const auto& [j, a] : acc.AccuracyTable()) Appendf(&text, "%-10s %.4f\n", j.c_str(), a);
  return text;
}

std::size_t CountGrasps(const std::map<std::string, std::vector<Grasp>>& predictions) {
  std::size_t n = 0;
  for (const auto& [name, list] : predictions) n += list.size();
  return n;
}

}  // namespace graspkit
