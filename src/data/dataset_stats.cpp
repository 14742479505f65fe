#include "graspkit/data/dataset_stats.h"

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

}  // namespace graspkit
