// `graspkit eval`'s parameters (graspkit/pipeline/evaluation_run.h): the combinations refused
// before any data loads.
#include "graspkit/pipeline/evaluation_run.h"

#include <gtest/gtest.h>

#include "error_of.h"

namespace graspkit {
namespace {

using test::ErrorOf;

TEST(EvaluationRunParams, RescoreAndScoreIntoNeedTheirFlags) {
  EvaluationRunParams p;
  EXPECT_NO_THROW(p.Validate());
  p.rescore = true;
  EXPECT_EQ(ErrorOf<std::invalid_argument>([&] { p.Validate(); }), "--rescore needs --folds");
  p.folds = 5;
  EXPECT_NO_THROW(p.Validate());
  p.rescore = false;
  p.score_into = "into";
  p.variant_given = false;
  EXPECT_EQ(ErrorOf<std::invalid_argument>([&] { p.Validate(); }),
            "--score-into needs --variant, --tta, --zoom or --accurate");
  p.inference.tta = nets::TtaMode::kFlips;
  EXPECT_NO_THROW(p.Validate());
  p.inference.tta = nets::TtaMode::kNone;
  p.variant_given = true;
  EXPECT_NO_THROW(p.Validate());
}

}  // namespace
}  // namespace graspkit
