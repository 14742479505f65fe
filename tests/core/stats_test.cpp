#include "graspkit/core/stats.h"
#include "graspkit/core/text.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include <gtest/gtest.h>

namespace graspkit {
namespace {

TEST(Stats, MedianOfOddAndEvenCounts) {
  EXPECT_DOUBLE_EQ(Median({3, 1, 2}), 2.0);
  EXPECT_DOUBLE_EQ(Median({4, 1, 3, 2}), 2.5);  // the mean of the two middle values
  EXPECT_DOUBLE_EQ(Median({}), 0.0);
  EXPECT_DOUBLE_EQ(Median({7}), 7.0);
}

TEST(Stats, PercentileInterpolatesLinearly) {
  const std::vector<double> v{10, 20, 30, 40, 50};
  EXPECT_DOUBLE_EQ(Percentile(v, 0.0), 10.0);
  EXPECT_DOUBLE_EQ(Percentile(v, 1.0), 50.0);
  EXPECT_DOUBLE_EQ(Percentile(v, 0.25), 20.0);
  EXPECT_DOUBLE_EQ(Percentile(v, 0.95), 48.0);  // NumPy: np.percentile([10..50], 95) = 48
  EXPECT_DOUBLE_EQ(Percentile(v, 0.5), Median(v));
}

TEST(Stats, BadInputIsRejected) {
  EXPECT_THROW(Percentile({1, 2}, 1.5), std::invalid_argument);
  EXPECT_THROW(Percentile({1, 2}, -0.1), std::invalid_argument);
  EXPECT_THROW(Median({1, std::numeric_limits<double>::quiet_NaN()}), std::invalid_argument);
}

TEST(Stats, SummaryFields) {
  const SampleSummary s = Summarize({5, 1, 4, 2, 3});
  EXPECT_EQ(s.count, 5);
  EXPECT_DOUBLE_EQ(s.min, 1);
  EXPECT_DOUBLE_EQ(s.max, 5);
  EXPECT_DOUBLE_EQ(s.median, 3);
  EXPECT_DOUBLE_EQ(s.mean, 3);
  EXPECT_DOUBLE_EQ(s.p95, 4.8);
  EXPECT_EQ(Summarize({}).count, 0);
}

TEST(Text, PlainDecimalIsTheOneNumberRule) {
  for (const char* ok : {"0", "-3", "+4.5", ".5", "5.", "1e-3", "2E+10"}) EXPECT_TRUE(IsPlainDecimal(ok)) << ok;
  for (const char* bad : {"", "-", ".", "0x1A", "inf", "nan", "1e", "1e5x", "1 2", " 1"}) {
    EXPECT_FALSE(IsPlainDecimal(bad)) << bad;
  }
}

}  // namespace
}  // namespace graspkit
