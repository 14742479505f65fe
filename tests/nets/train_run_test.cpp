// RunTraining's report (`graspkit train` as one call): the result as JSON and as text, and a
// missing data folder refused before anything trains.
#include "graspkit/nets/train_run.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "graspkit/core/error.h"

namespace graspkit::nets {
namespace {

TEST(TrainRun, ReportsTheRunTheMasksAndTheExport) {
  TrainRunParams p;
  p.out = "run.pt";
  p.export_path = "model.pt";
  TrainRunResult r;
  r.train.finished = true;
  r.train.epochs_completed = 2;
  r.train.steps = 10;
  r.exported = true;
  r.train_images = 7;
  r.masks.from_colour = 5;
  r.masks.without = 2;
  r.monitor_set = "train";
  const nlohmann::json j = TrainRunJson(r, p);
  EXPECT_EQ(j["checkpoint"], "run.pt");
  EXPECT_EQ(j["exported"], "model.pt");
  EXPECT_EQ(j["train_images"], 7);
  EXPECT_EQ(j["object_masks"]["from_colour"], 5);
  EXPECT_EQ(j["object_masks"]["without"], 2);
  EXPECT_EQ(j["monitor_set"], "train");
  EXPECT_EQ(j["epochs_completed"], 2);
  const std::string text = FormatTrainRun(r, p);
  EXPECT_EQ(text.rfind("finished after 2 epoch(s), 10 iterations", 0), 0u) << text;
  EXPECT_NE(text.find("checkpoint run.pt\nmodel exported to model.pt\n"), std::string::npos) << text;
  r.exported = false;
  EXPECT_TRUE(TrainRunJson(r, p)["exported"].is_null());
  EXPECT_EQ(FormatTrainRun(r, p).find("exported"), std::string::npos);
}

TEST(TrainRun, AMissingFolderIsADataError) {
  TrainRunParams p;
  p.data = {"/nonexistent/graspkit-train-run"};
  EXPECT_THROW(RunTraining(p), DataError);
}

}  // namespace
}  // namespace graspkit::nets
