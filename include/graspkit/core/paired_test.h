#pragma once
/// @file
/// Paired comparison of two classifiers scored on the same test items (two models on the same
/// held-out images): the difference of their accuracies, its standard error, and McNemar's exact
/// test on the discordant pairs. Two accuracies measured on the same images are correlated, so
/// their difference is far better determined than the two separate standard errors suggest.

#include <vector>

namespace graspkit {

/// The 2×2 table of a paired comparison and what follows from it.
struct PairedComparison {
  int n = 0;         ///< Items scored by both.
  int both = 0;      ///< Correct for A and for B.
  int only_a = 0;    ///< Correct for A, wrong for B.
  int only_b = 0;    ///< Wrong for A, correct for B.
  int neither = 0;   ///< Wrong for both.
  double accuracy_a = 0;  ///< (both + only_a) / n; 0 when n = 0.
  double accuracy_b = 0;  ///< (both + only_b) / n; 0 when n = 0.
  double difference = 0;  ///< accuracy_a − accuracy_b = (only_a − only_b) / n.
  /// Standard error of `difference` for paired proportions:
  /// √(only_a + only_b − (only_a − only_b)²/n) / n.
  double standard_error = 0;
  /// Two-sided exact McNemar p-value: P(a result as unbalanced as the discordant pairs' under
  /// "A and B are equally good"), from Binomial(only_a + only_b, ½). 1 when there are none.
  double p_value = 1;
};

/// Compares per-item correctness. Items are taken as independent (a full frame and a crop of the
/// same scene are two items). @throws std::invalid_argument when a.size() != b.size().
PairedComparison ComparePaired(const std::vector<bool>& a, const std::vector<bool>& b);

/// Builds the comparison from the counts of its 2×2 table. With n = 0 only the counts and
/// p = 1 mean anything. @throws std::invalid_argument for a negative count.
PairedComparison ComparePairedCounts(int both, int only_a, int only_b, int neither);

/// Two-sided exact McNemar p-value for `only_a` and `only_b` discordant pairs:
/// min(1, 2 · P(X ≤ min(only_a, only_b))), X ~ Binomial(only_a + only_b, ½).
/// @throws std::invalid_argument for a negative count.
double McNemarExactP(int only_a, int only_b);

}  // namespace graspkit
