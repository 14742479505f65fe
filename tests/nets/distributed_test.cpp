// The launcher's environment → DistributedEnv, the micro-batch assignment, and gradient
// accumulation in one process (the data-parallel runs themselves: cli/distributed_cli_test.cpp).
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>
#include <torch/torch.h>

#include <cmath>
#include <set>

#include "graspkit/nets/distributed.h"
#include "graspkit/nets/train.h"
#include "nets/checkpoint.h"
#include "test_util.h"

namespace graspkit::nets {
namespace {

using Env = std::map<std::string, std::string>;

// The one-line message of the invalid_argument `env` raises.
std::string ErrorOf(const Env& env) {
  try {
    DistributedEnvFromMap(env);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(DistributedEnv, NoLauncherIsOneProcess) {
  const DistributedEnv d = DistributedEnvFromMap({{"HOME", "/root"}, {"MASTER_PORT", "bad"}});
  EXPECT_FALSE(d.distributed());
  EXPECT_EQ(d.world_size, 1);
  EXPECT_EQ(d.rank, 0);
  EXPECT_EQ(d.launcher, "");
}

TEST(DistributedEnv, ReadsTorchrunsVariables) {
  const DistributedEnv d = DistributedEnvFromMap({{"RANK", "3"},
                                                  {"WORLD_SIZE", "4"},
                                                  {"LOCAL_RANK", "1"},
                                                  {"MASTER_ADDR", "10.0.0.7"},
                                                  {"MASTER_PORT", "29611"},
                                                  {"TORCHELASTIC_USE_AGENT_STORE", "True"},
                                                  {"TORCHELASTIC_RESTART_COUNT", "2"},
                                                  {"SLURM_NTASKS", "9"},
                                                  {"SLURM_PROCID", "8"}});
  EXPECT_TRUE(d.distributed());
  EXPECT_EQ(d.launcher, "torchrun");  // WORLD_SIZE wins over Slurm's
  EXPECT_EQ(d.rank, 3);
  EXPECT_EQ(d.world_size, 4);
  EXPECT_EQ(d.local_rank, 1);
  EXPECT_EQ(d.master_addr, "10.0.0.7");
  EXPECT_EQ(d.master_port, 29611);
  EXPECT_TRUE(d.use_agent_store);
  EXPECT_EQ(d.run_tag, "2");
  EXPECT_DOUBLE_EQ(d.timeout_s, 60.0);
  // WORLD_SIZE=1 is a one-process run, whatever else is set.
  EXPECT_FALSE(DistributedEnvFromMap({{"WORLD_SIZE", "1"}, {"RANK", "0"}}).distributed());
}

TEST(DistributedEnv, ReadsSlurmsVariablesWithTheFirstHostAsMaster) {
  Env env{{"SLURM_PROCID", "5"},  {"SLURM_NTASKS", "8"},    {"SLURM_LOCALID", "1"},
          {"SLURM_JOB_ID", "77"}, {"SLURM_JOB_NODELIST", "gpu[07-10],cpu1"}};
  DistributedEnv d = DistributedEnvFromMap(env);
  EXPECT_EQ(d.launcher, "slurm");
  EXPECT_EQ(d.rank, 5);
  EXPECT_EQ(d.world_size, 8);
  EXPECT_EQ(d.local_rank, 1);
  EXPECT_EQ(d.master_addr, "gpu07");
  EXPECT_EQ(d.master_port, 29500);
  EXPECT_EQ(d.run_tag, "slurm77");
  env["MASTER_ADDR"] = "login2";
  env["MASTER_PORT"] = "12345";
  env["GRASPKIT_DIST_TIMEOUT_S"] = "2.5";
  d = DistributedEnvFromMap(env);
  EXPECT_EQ(d.master_addr, "login2");
  EXPECT_EQ(d.master_port, 12345);
  EXPECT_DOUBLE_EQ(d.timeout_s, 2.5);
}

TEST(DistributedEnv, FirstSlurmHost) {
  EXPECT_EQ(FirstSlurmHost("node[01-04]"), "node01");
  EXPECT_EQ(FirstSlurmHost("a,b"), "a");
  EXPECT_EQ(FirstSlurmHost("gpu17"), "gpu17");
  EXPECT_EQ(FirstSlurmHost("n[3,5-9]"), "n3");
  EXPECT_EQ(FirstSlurmHost("rack[2-3]-n[7,9],x"), "rack2-n7");
  EXPECT_EQ(FirstSlurmHost("n[001-004]-ib"), "n001-ib");
  for (const std::string bad : {"", "node[01-04", "node01]", ",a", "a[[1]]"}) {
    EXPECT_THROW(FirstSlurmHost(bad), std::invalid_argument) << bad;
  }
}

TEST(DistributedEnv, BadValuesAreOneLineErrorsNamingThem) {
  const Env base{{"RANK", "0"}, {"WORLD_SIZE", "2"}, {"MASTER_ADDR", "127.0.0.1"}, {"MASTER_PORT", "29500"}};
  auto with = [&](const std::string& k, const std::string& v) {
    Env e = base;
    e[k] = v;
    return e;
  };
  auto without = [&](const std::string& k) {
    Env e = base;
    e.erase(k);
    return e;
  };
  EXPECT_NO_THROW(DistributedEnvFromMap(base));
  EXPECT_EQ(ErrorOf(with("WORLD_SIZE", "0")), "WORLD_SIZE: expected an integer ≥ 1, got \"0\"");
  EXPECT_EQ(ErrorOf(with("WORLD_SIZE", "two")), "WORLD_SIZE: expected an integer ≥ 1, got \"two\"");
  EXPECT_EQ(ErrorOf(with("RANK", "2")), "RANK: expected 0..1 (WORLD_SIZE=2), got \"2\"");
  EXPECT_EQ(ErrorOf(with("RANK", "-1")), "RANK: expected 0..1 (WORLD_SIZE=2), got \"-1\"");
  EXPECT_EQ(ErrorOf(without("RANK")), "RANK is not set (WORLD_SIZE=2 is)");
  EXPECT_EQ(ErrorOf(with("MASTER_PORT", "70000")), "MASTER_PORT: expected a port 1..65535, got \"70000\"");
  EXPECT_EQ(ErrorOf(with("MASTER_PORT", "29500x")), "MASTER_PORT: expected a port 1..65535, got \"29500x\"");
  EXPECT_EQ(ErrorOf(without("MASTER_ADDR")), "MASTER_ADDR is not set (WORLD_SIZE=2 is)");
  EXPECT_EQ(ErrorOf(with("LOCAL_RANK", "-3")), "LOCAL_RANK: expected an integer ≥ 0, got \"-3\"");
  EXPECT_EQ(ErrorOf(with("GRASPKIT_DIST_TIMEOUT_S", "0")), "GRASPKIT_DIST_TIMEOUT_S: expected seconds in (0, 3600], got \"0\"");
  EXPECT_EQ(ErrorOf({{"SLURM_NTASKS", "2"}, {"SLURM_PROCID", "1"}}),
            "MASTER_ADDR is not set (SLURM_NTASKS=2 is, and SLURM_JOB_NODELIST is not)");
  EXPECT_EQ(ErrorOf({{"SLURM_NTASKS", "2"}, {"SLURM_PROCID", "2"}, {"SLURM_JOB_NODELIST", "a"}}),
            "SLURM_PROCID: expected 0..1 (SLURM_NTASKS=2), got \"2\"");
}

// Rank r's micro-batch k is the one-process run's accumulation step r·K + k: the slices of all
// micro-batches are disjoint and cover the step's batch.
TEST(DistributedEnv, MicroBatchesPartitionTheBatch) {
  const int batch = 12;
  for (int micro_batches : {1, 2, 3, 4, 6, 12}) {
    std::set<int> seen;
    for (int m = 0; m < micro_batches; ++m) {
      const MicroBatchSlice s = MicroBatchOf(batch, micro_batches, m);
      EXPECT_EQ(s.end - s.begin, batch / micro_batches);
      for (int b = s.begin; b < s.end; ++b) EXPECT_TRUE(seen.insert(b).second) << b;
    }
    EXPECT_EQ(seen.size(), static_cast<size_t>(batch));
  }
}

// --- gradient accumulation in one process ---

std::vector<LabeledImage> Images() {
  std::vector<LabeledImage> out;
  for (int i = 0; i < 4; ++i) {
    LabeledImage im;
    im.name = test::SampleName(100 + i);
    im.id = 100 + i;
    im.bgr = cv::Mat(48, 64, CV_8UC3, cv::Scalar(60 + 30 * i, 120, 200 - 25 * i));
    cv::rectangle(im.bgr, cv::Rect(10 + 8 * i, 12, 20, 10), cv::Scalar(20, 40, 60), cv::FILLED);
    im.grasps.push_back(Grasp{20.0 + 8 * i, 17, 20, 10, 0.3 * i});
    out.push_back(im);
  }
  return out;
}

ModelConfig Tiny() {
  ModelConfig m;
  m.backbone_width = 0.125;
  m.pyramid_channels = 16;
  m.attention_channels = 8;
  m.head_hidden = 16;
  m.input_width = 64;
  m.input_height = 64;
  m.segmentation_channels = 0;
  m.center_channels = 0;
  return m;
}

TrainConfig Short() {
  TrainConfig t;
  t.epochs = 2;
  t.batch_size = 4;
  t.threads = 1;
  t.seed = 5;
  t.warmup_iters = 2;
  t.checkpoint_every_iters = 0;
  return t;
}

std::vector<std::pair<std::string, torch::Tensor>> Weights(const std::filesystem::path& p) {
  LoadedCheckpoint c = LoadCheckpoint(p);
  std::vector<std::pair<std::string, torch::Tensor>> out;
  for (const auto& item : c.model->named_parameters()) out.emplace_back(item.key(), item.value().clone());
  for (const auto& item : c.model->named_buffers()) out.emplace_back(item.key(), item.value().clone());
  return out;
}

TEST(Accumulate, KeyIsOptionalAndMustDivideTheBatch) {
  nlohmann::json j = ToJson(TrainConfig{});
  EXPECT_EQ(j.at("accumulate_steps"), 1);
  j.erase("accumulate_steps");  // a configuration written before the key existed
  EXPECT_EQ(TrainConfigFromJson(j).accumulate_steps, 1);
  TrainConfig t;
  t.batch_size = 12;
  t.accumulate_steps = 5;
  try {
    t.Validate();
    ADD_FAILURE() << "5 was accepted for a batch of 12";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "accumulate_steps: expected a divisor of batch_size 12, got 5");
  }
  t.accumulate_steps = 0;
  EXPECT_THROW(t.Validate(), std::invalid_argument);
  t.accumulate_steps = 4;
  EXPECT_NO_THROW(t.Validate());
  // A training set smaller than the batch: the batch it gives must split too.
  test::TempDir dir;
  TrainConfig small = Short();
  small.batch_size = 8;
  small.accumulate_steps = 8;  // the batch becomes the 4 images
  EXPECT_THROW(TrainDetector(Tiny(), small, Images(), {}, TrainRun{dir.path() / "x.pt", false}), std::invalid_argument);
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "x.pt"));
}

// K micro-batches step on their mean gradient: with K = 2 the run trains (the loss is finite,
// the weights move), differs from K = 1 (other batch-norm statistics per micro-batch), and is
// reproducible; K = 1 is the default.
TEST(Accumulate, TwoMicroBatchesTrainReproducibly) {
  test::TempDir dir;
  const std::vector<LabeledImage> images = Images();
  TrainConfig one = Short(), two = Short();
  two.accumulate_steps = 2;
  ASSERT_TRUE(TrainDetector(Tiny(), one, images, {}, TrainRun{dir.path() / "k1.pt", false}).finished);
  const TrainResult r = TrainDetector(Tiny(), two, images, {}, TrainRun{dir.path() / "k2.pt", false});
  ASSERT_TRUE(r.finished);
  EXPECT_EQ(r.steps, 2);  // one step an epoch: --batch stays the images per step
  EXPECT_TRUE(std::isfinite(r.history.back().loss.total));
  ASSERT_TRUE(TrainDetector(Tiny(), two, images, {}, TrainRun{dir.path() / "k2b.pt", false}).finished);
  const auto w1 = Weights(dir.path() / "k1.pt"), w2 = Weights(dir.path() / "k2.pt"),
             w2b = Weights(dir.path() / "k2b.pt");
  ASSERT_EQ(w1.size(), w2.size());
  bool any_differs = false;
  for (size_t i = 0; i < w1.size(); ++i) {
    EXPECT_TRUE(torch::equal(w2[i].second, w2b[i].second)) << w2[i].first;
    if (w1[i].second.is_floating_point() && !torch::equal(w1[i].second, w2[i].second)) any_differs = true;
  }
  EXPECT_TRUE(any_differs);
  EXPECT_EQ(LoadCheckpoint(dir.path() / "k2.pt").state->config.accumulate_steps, 2);
}

}  // namespace
}  // namespace graspkit::nets
