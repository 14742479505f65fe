#include "graspkit/core/paired_test.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "graspkit/core/error.h"

namespace graspkit {

double McNemarExactP(int only_a, int only_b) {
  if (only_a < 0 || only_b < 0) {
    throw std::invalid_argument(internal::Concat("discordant counts must be >= 0, got ", only_a, " and ", only_b));
  }
  const int m = only_a + only_b;
  if (m == 0) return 1.0;
  const int k = std::min(only_a, only_b);
  // P(X ≤ k) for X ~ Binomial(m, ½): terms C(m, i) / 2^m by the recurrence
  // C(m, i + 1) = C(m, i) · (m − i) / (i + 1), in log space (2^-m underflows from m ≈ 1075).
  double log_term = m * std::log(0.5);
  double tail = 0;
  for (int i = 0; i <= k; ++i) {
    tail += std::exp(log_term);
    log_term += std::log(static_cast<double>(m - i)) - std::log(i + 1.0);
  }
  return std::min(1.0, 2.0 * tail);
}

PairedComparison ComparePairedCounts(int both, int only_a, int only_b, int neither) {
  if (both < 0 || only_a < 0 || only_b < 0 || neither < 0) {
    throw std::invalid_argument(internal::Concat("paired counts must be >= 0, got ", both, ", ", only_a, ", ",
                                                 only_b, ", ", neither));
  }
  PairedComparison c;
  c.both = both;
  c.only_a = only_a;
  c.only_b = only_b;
  c.neither = neither;
  c.n = both + only_a + only_b + neither;
  c.p_value = McNemarExactP(only_a, only_b);
  if (c.n == 0) return c;
  const double n = c.n;
  c.accuracy_a = (both + only_a) / n;
  c.accuracy_b = (both + only_b) / n;
  c.difference = (only_a - only_b) / n;
  const double d = only_a - only_b;
  c.standard_error = std::sqrt(std::max(0.0, only_a + only_b - d * d / n)) / n;
  return c;
}

PairedComparison ComparePaired(const std::vector<bool>& a, const std::vector<bool>& b) {
  if (a.size() != b.size()) {
    throw std::invalid_argument(internal::Concat("paired comparison of ", a.size(), " and ", b.size(), " items"));
  }
  int both = 0, only_a = 0, only_b = 0, neither = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    if (a[i] && b[i]) {
      ++both;
    } else if (a[i]) {
      ++only_a;
    } else if (b[i]) {
      ++only_b;
    } else {
      ++neither;
    }
  }
  return ComparePairedCounts(both, only_a, only_b, neither);
}

}  // namespace graspkit
