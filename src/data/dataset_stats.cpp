#include "graspkit/data/dataset_stats.h"

#include "graspkit/core/text.h"

#include "graspkit/core/error.h"

#include "graspkit/core/angles.h"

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

RectangleMetricAccumulator ScorePredictions(const std::map<std::string, std::vector<Grasp>>& predictions,
                                            const std::vector<CornellSample>& samples, const std::string& what) {
  std::map<std::string, const CornellSample*> by_name;
  for (const CornellSample& s : samples) {
    const auto [it, inserted] = by_name.emplace(s.name, &s);
    GRASPKIT_CHECK_DATA(inserted, "image id ", s.name, " appears twice: ", it->second->rgb.string(), " and ",
                        s.rgb.string());
  }
  for (const auto& [name, grasps] : predictions) {
    GRASPKIT_CHECK_DATA(by_name.count(name) != 0, what, ": sample \"", EscapeForMessage(name), "\" is not in the data");
  }
  RectangleMetricAccumulator acc;
  for (const auto& [name, sample] : by_name) {
    const auto it = predictions.find(name);
    acc.AddTop1(it == predictions.end() ? nullptr : &it->second, LoadLabels(*sample).positive);
  }
  return acc;
}

}  // namespace graspkit
