// Numbers written as text: the one check behind the command line's numeric options, and lists
// of numbers such as "x y z roll pitch yaw".
#include "graspkit/core/text.h"

#include <stdexcept>

#include <gtest/gtest.h>

#include "error_of.h"

namespace graspkit {
namespace {

const NumberRule kThreads{1, 256, true, "an integer in [1, 256]"};
const NumberRule kSeed{0, 1e6, true, "an integer in [0, 1000000]"};
const NumberRule kPositive{1e-300, 1e300, false, "a finite number > 0"};

TEST(NumberText, AcceptsPlainDecimalsInRange) {
  EXPECT_EQ(CheckNumberText("1", kThreads), "");
  EXPECT_EQ(CheckNumberText("256", kThreads), "");
  EXPECT_EQ(CheckNumberText("0.5", kPositive), "");
  EXPECT_EQ(CheckNumberText("2e-3", kPositive), "");
  EXPECT_EQ(CheckNumberText("0", kSeed), "");
}

TEST(NumberText, NamesWhatIsWrong) {
  EXPECT_EQ(CheckNumberText("abc", kThreads), "\"abc\" is not a number");
  EXPECT_EQ(CheckNumberText("", kThreads), "\"\" is not a number");
  EXPECT_EQ(CheckNumberText(" 3", kThreads), "\" 3\" is not a number");
  EXPECT_EQ(CheckNumberText("3x", kThreads), "\"3x\" is not a number");
  EXPECT_EQ(CheckNumberText("100000", kThreads), "must be an integer in [1, 256], got 100000");
  EXPECT_EQ(CheckNumberText("2.5", kThreads), "must be an integer in [1, 256], got 2.5");
  EXPECT_EQ(CheckNumberText("0x10", kThreads), "must be an integer in [1, 256], got 0x10");
  EXPECT_EQ(CheckNumberText("-1", kSeed), "must be a non-negative integer, got -1");
  EXPECT_EQ(CheckNumberText("nan", kPositive), "must be a finite number > 0, got nan");
  EXPECT_EQ(CheckNumberText("inf", kPositive), "must be a finite number > 0, got inf");
  EXPECT_EQ(CheckNumberText("0", kPositive), "must be a finite number > 0, got 0");
}

TEST(NumberList, ReadsExactlyTheCount) {
  const std::vector<double> v = ParseNumbers(" 1 -2.5\t3e1 ", "--pose", 3, "\"x y z\"");
  ASSERT_EQ(v.size(), 3u);
  EXPECT_DOUBLE_EQ(v[0], 1.0);
  EXPECT_DOUBLE_EQ(v[1], -2.5);
  EXPECT_DOUBLE_EQ(v[2], 30.0);
}

TEST(NumberList, ErrorsNameTheTextAndTheBadToken) {
  using test::ErrorOf;
  EXPECT_EQ(ErrorOf<std::invalid_argument>([] { ParseNumbers("1 x 3", "--pose", 3, "\"x y z\""); }),
            "--pose: \"x\" is not a number (expected \"x y z\")");
  EXPECT_EQ(ErrorOf<std::invalid_argument>([] { ParseNumbers("1 0x2 3", "--pose", 3, "\"x y z\""); }),
            "--pose: \"0x2\" is not a number (expected \"x y z\")");
  EXPECT_EQ(ErrorOf<std::invalid_argument>([] { ParseNumbers("1 inf 3", "--pose", 3, "\"x y z\""); }),
            "--pose: values must be finite, got \"1 inf 3\"");
  EXPECT_EQ(ErrorOf<std::invalid_argument>([] { ParseNumbers("1 2", "--pose", 3, "\"x y z\""); }),
            "--pose expects 3 numbers \"x y z\", got \"1 2\"");
}

TEST(WroteLines, OneLinePerFileGivenInOrder) {
  EXPECT_EQ(WroteLines({"a.csv", "", "b.png"}), "wrote a.csv\nwrote b.png\n");
  EXPECT_EQ(WroteLines({}), "");
  EXPECT_EQ(WroteLines({""}), "");
}

}  // namespace
}  // namespace graspkit
