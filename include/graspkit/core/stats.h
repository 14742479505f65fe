#pragma once
/// @file
/// Summary statistics of a sample: the one definition of median and percentile that every
/// report (benchmarks, simulation trials, evaluation) uses. std only.

#include <vector>

namespace graspkit {

/// The p-quantile by linear interpolation between order statistics (NumPy's default, "type 7"):
/// p = 0 is the minimum, p = 1 the maximum, p = 0.5 the median (the mean of the two middle
/// values for an even count). 0 for an empty sample.
/// @throws std::invalid_argument when p is outside [0, 1] or a value is NaN.
double Percentile(std::vector<double> values, double p);

/// Percentile(values, 0.5).
double Median(std::vector<double> values);

/// The arithmetic mean; 0 for an empty sample.
double Mean(const std::vector<double>& values);

/// The figures a benchmark table reports. All 0 for an empty sample.
struct SampleSummary {
  int count = 0;
  double min = 0, median = 0, mean = 0, p95 = 0, max = 0;
};
SampleSummary Summarize(const std::vector<double>& values);

}  // namespace graspkit
