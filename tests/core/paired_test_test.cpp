#include "graspkit/core/paired_test.h"

#include <cmath>
#include <random>
#include <stdexcept>

#include <gtest/gtest.h>

namespace graspkit {
namespace {

TEST(PairedTest, McNemarExactMatchesTheBinomialTail) {
  // 2 · P(X ≤ k), X ~ Binomial(m, ½), summed exactly (Python's math.comb) for the references.
  EXPECT_NEAR(McNemarExactP(1, 9), 0.021484375, 1e-12);  // 2 · 11 / 1024
  EXPECT_NEAR(McNemarExactP(9, 1), 0.021484375, 1e-12);  // two-sided: symmetric
  EXPECT_NEAR(McNemarExactP(0, 5), 0.0625, 1e-12);
  EXPECT_NEAR(McNemarExactP(40, 60), 0.05688793364098079, 1e-10);
  EXPECT_NEAR(McNemarExactP(700, 800), 0.010559255466711544, 1e-9);  // large m: log space
  EXPECT_NEAR(McNemarExactP(1000, 1200), 2.1817026407914712e-05, 1e-12);  // 2^-2200 underflows
  EXPECT_EQ(McNemarExactP(7, 7), 1.0);  // capped at 1
  EXPECT_EQ(McNemarExactP(0, 0), 1.0);
  EXPECT_THROW(McNemarExactP(-1, 3), std::invalid_argument);
}

TEST(PairedTest, TableDifferenceAndStandardError) {
  // A right on 0-7, B right on 2-9, of 12 items: both 6, only A 2, only B 2, neither 2.
  std::vector<bool> a(12, false), b(12, false);
  for (int i = 0; i < 8; ++i) a[i] = true;
  for (int i = 2; i < 10; ++i) b[i] = true;
  PairedComparison c = ComparePaired(a, b);
  EXPECT_EQ(c.n, 12);
  EXPECT_EQ(c.both, 6);
  EXPECT_EQ(c.only_a, 2);
  EXPECT_EQ(c.only_b, 2);
  EXPECT_EQ(c.neither, 2);
  EXPECT_DOUBLE_EQ(c.accuracy_a, 8.0 / 12);
  EXPECT_DOUBLE_EQ(c.accuracy_b, 8.0 / 12);
  EXPECT_DOUBLE_EQ(c.difference, 0.0);
  EXPECT_DOUBLE_EQ(c.standard_error, std::sqrt(4.0) / 12);
  EXPECT_EQ(c.p_value, 1.0);

  c = ComparePairedCounts(80, 9, 1, 10);
  EXPECT_DOUBLE_EQ(c.difference, 0.08);
  EXPECT_DOUBLE_EQ(c.standard_error, std::sqrt(10 - 64.0 / 100) / 100);
  EXPECT_NEAR(c.p_value, 0.021484375, 1e-12);
  // Identical classifiers: no discordant pair, no uncertainty in the difference.
  c = ComparePaired(a, a);
  EXPECT_EQ(c.difference, 0.0);
  EXPECT_EQ(c.standard_error, 0.0);
  EXPECT_EQ(ComparePaired({}, {}).n, 0);
  EXPECT_THROW(ComparePaired(a, {true}), std::invalid_argument);
  // The vector form and the table form agree on seeded random items.
  std::mt19937 rng(7);
  std::vector<bool> x(500), y(500);
  int t[4] = {0, 0, 0, 0};
  for (size_t i = 0; i < x.size(); ++i) {
    x[i] = rng() % 10 < 8;
    y[i] = rng() % 10 < 7;
    ++t[(x[i] ? 0 : 2) + (y[i] ? 0 : 1)];
  }
  const PairedComparison v = ComparePaired(x, y), w = ComparePairedCounts(t[0], t[1], t[2], t[3]);
  EXPECT_EQ(v.only_a, w.only_a);
  EXPECT_EQ(v.only_b, w.only_b);
  EXPECT_DOUBLE_EQ(v.difference, w.difference);
  EXPECT_DOUBLE_EQ(v.p_value, w.p_value);
  EXPECT_THROW(ComparePairedCounts(1, -2, 0, 0), std::invalid_argument);
}

}  // namespace
}  // namespace graspkit
