#include "graspkit/core/stats.h"

#include <algorithm>
#include <cmath>

#include "graspkit/core/error.h"

namespace graspkit {

double Percentile(std::vector<double> v, double p) {
  GRASPKIT_CHECK_ARG(p >= 0.0 && p <= 1.0, "percentile must be in [0, 1], got ", p);
  if (v.empty()) return 0.0;
  for (double x : v) GRASPKIT_CHECK_ARG(!std::isnan(x), "percentile of a sample holding NaN");
  std::sort(v.begin(), v.end());
  const double pos = p * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

double Median(std::vector<double> v) { return Percentile(std::move(v), 0.5); }

double Mean(const std::vector<double>& v) {
  if (v.empty()) return 0.0;
  double sum = 0.0;
  for (double x : v) sum += x;
  return sum / static_cast<double>(v.size());
}

SampleSummary Summarize(const std::vector<double>& v) {
  SampleSummary s;
  if (v.empty()) return s;
  s.count = static_cast<int>(v.size());
  s.min = *std::min_element(v.begin(), v.end());
  s.max = *std::max_element(v.begin(), v.end());
  s.median = Median(v);
  s.mean = Mean(v);
  s.p95 = Percentile(v, 0.95);
  return s;
}

}  // namespace graspkit
