// Data-parallel `graspkit train` (issue 26): two ranks on loopback against one accumulating
// process, a killed rank and the resume after it, and every bad environment the issue names.
// The ranks are started with the launcher's environment set by hand (what torchrun sets), so the
// tests need no torchrun; each is bounded by its timeouts.
#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <torch/torch.h>

#include "nets/checkpoint.h"
#include "test_util.h"

namespace graspkit::test {
namespace {

using Clock = std::chrono::steady_clock;
using Env = std::map<std::string, std::string>;

// The tiny network of the CLI tests, one thread, no augmentation randomness left out.
const std::vector<std::string> kTiny{"--width", "0.125", "--channels", "16", "--head-hidden", "16", "--input",
                                     "64x64", "--threads", "1", "--seed", "3", "-q"};

// A port nobody listens on now (bound, read, closed).
int FreePort() {
  const int s = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a);
  socklen_t len = sizeof a;
  getsockname(s, reinterpret_cast<sockaddr*>(&a), &len);
  close(s);
  return ntohs(a.sin_port);
}

// One started graspkit process: its stderr goes to a file.
struct Proc {
  pid_t pid = -1;
  std::string err_file;
  int code = -1;  // exit status once waited for; -1 killed by a signal or still running

  std::string Err() const {
    std::ifstream f(err_file);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
  }
  // Waits at most `timeout_s`; false when the process still runs (it is then killed).
  bool Wait(double timeout_s) {
    const auto deadline = Clock::now() + std::chrono::milliseconds(static_cast<int>(timeout_s * 1000));
    while (Clock::now() < deadline) {
      int status = 0;
      const pid_t r = waitpid(pid, &status, WNOHANG);
      if (r == pid) {
        code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
        pid = -1;
        return true;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    Kill();
    return false;
  }
  void Kill() {
    if (pid <= 0) return;
    kill(pid, SIGKILL);
    waitpid(pid, nullptr, 0);
    pid = -1;
  }
  ~Proc() { Kill(); }
};

// Starts `graspkit ARGS` with `env` added to this process's environment (and the launcher
// variables of this process removed first).
std::unique_ptr<Proc> Start(const std::vector<std::string>& args, const Env& env, const std::string& err_file,
                            const std::vector<std::string>& launcher = {}) {
  auto p = std::make_unique<Proc>();
  p->err_file = err_file;
  const pid_t pid = fork();
  if (pid == 0) {
    for (const char* k : {"RANK", "WORLD_SIZE", "LOCAL_RANK", "MASTER_ADDR", "MASTER_PORT", "SLURM_NTASKS",
                          "SLURM_PROCID", "SLURM_LOCALID", "TORCHELASTIC_USE_AGENT_STORE"}) {
      unsetenv(k);
    }
    for (const auto& [k, v] : env) setenv(k.c_str(), v.c_str(), 1);
    const int fd = open(err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(fd, 2);
    const int null = open("/dev/null", O_WRONLY);
    dup2(null, 1);
    std::vector<char*> argv;
    for (const std::string& a : launcher) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(const_cast<char*>(GRASPKIT_LAB_EXE));
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  p->pid = pid;
  return p;
}

Env RankEnv(int rank, int world, int port, double timeout_s = 30) {
  return {{"RANK", std::to_string(rank)},      {"WORLD_SIZE", std::to_string(world)},
          {"LOCAL_RANK", std::to_string(rank)}, {"MASTER_ADDR", "127.0.0.1"},
          {"MASTER_PORT", std::to_string(port)}, {"GRASPKIT_DIST_TIMEOUT_S", std::to_string(timeout_s)},
          {"OMP_NUM_THREADS", "1"}};
}

// Eight distinct images (a bar whose place, angle and colour depend on the id) and their labels.
void WriteImages(const std::filesystem::path& dir, int first_id, int count) {
  std::filesystem::create_directories(dir);
  for (int id = first_id; id < first_id + count; ++id) {
    const int k = id - first_id;
    cv::Mat bgr(48, 64, CV_8UC3, cv::Scalar(200 - 9 * k, 150 + 5 * k, 90 + 11 * k));
    cv::rectangle(bgr, cv::Rect(6 + 4 * k, 14 + k, 24, 10), cv::Scalar(30, 60 + 10 * k, 120), cv::FILLED);
    const std::string n = SampleName(id);
    cv::imwrite((dir / (n + "r.png")).string(), bgr);
    std::ofstream(dir / (n + "cpos.txt")) << 6 + 4 * k << " " << 14 + k << "\n"
                                          << 30 + 4 * k << " " << 14 + k << "\n"
                                          << 30 + 4 * k << " " << 24 + k << "\n"
                                          << 6 + 4 * k << " " << 24 + k << "\n";
  }
}

std::vector<std::string> Args(const std::filesystem::path& data, const std::filesystem::path& out,
                              std::vector<std::string> extra) {
  std::vector<std::string> a{"train", "--data", data.string(), "-o", out.string()};
  a.insert(a.end(), kTiny.begin(), kTiny.end());
  a.insert(a.end(), extra.begin(), extra.end());
  return a;
}

// Two ranks of one run; returns both, waited for.
std::vector<std::unique_ptr<Proc>> RunRanks(const std::filesystem::path& dir, const std::vector<std::string>& args0,
                                            const std::vector<std::string>& args1, double timeout_s = 120,
                                            double dist_timeout_s = 30) {
  const int port = FreePort();
  std::vector<std::unique_ptr<Proc>> ranks;
  ranks.push_back(Start(args0, RankEnv(0, 2, port, dist_timeout_s), (dir / "rank0.err").string()));
  ranks.push_back(Start(args1, RankEnv(1, 2, port, dist_timeout_s), (dir / "rank1.err").string()));
  for (auto& r : ranks) EXPECT_TRUE(r->Wait(timeout_s)) << "a rank did not finish in " << timeout_s << " s";
  return ranks;
}

std::unique_ptr<Proc> RunOne(const std::filesystem::path& dir, const std::vector<std::string>& args, const Env& env = {},
                             double timeout_s = 120) {
  auto p = Start(args, env, (dir / "one.err").string());
  EXPECT_TRUE(p->Wait(timeout_s));
  return p;
}

// max |a − b| / max |b| over every parameter and batch-norm buffer, and the largest |b|.
struct Diff {
  double max_abs = 0, max_ref = 0;
  double relative() const { return max_ref > 0 ? max_abs / max_ref : max_abs; }
};
Diff WeightDiff(const std::filesystem::path& a, const std::filesystem::path& b) {
  nets::LoadedCheckpoint ca = nets::LoadCheckpoint(a), cb = nets::LoadCheckpoint(b);
  Diff d;
  auto add = [&](const torch::Tensor& x, const torch::Tensor& y) {
    if (!x.is_floating_point()) {
      EXPECT_TRUE(torch::equal(x, y));
      return;
    }
    d.max_abs = std::max(d.max_abs, (x - y).abs().max().item<double>());
    d.max_ref = std::max(d.max_ref, y.abs().max().item<double>());
  };
  const auto pa = ca.model->named_parameters(), pb = cb.model->named_parameters();
  EXPECT_EQ(pa.size(), pb.size());
  for (const auto& item : pa) add(item.value(), pb[item.key()]);
  const auto ba = ca.model->named_buffers(), bb = cb.model->named_buffers();
  for (const auto& item : ba) add(item.value(), bb[item.key()]);
  return d;
}

bool OneErrorLine(const std::string& err, const std::string& needle) {
  return err.rfind("graspkit-lab: error: ", 0) == 0 && err.find(needle) != std::string::npos &&
         std::count(err.begin(), err.end(), '\n') == 1;
}

class DistributedCli : public ::testing::Test {
 protected:
  void SetUp() override {
    data_ = dir_.path() / "data";
    WriteImages(data_, 100, 8);
  }
  TempDir dir_;
  std::filesystem::path data_;
};

// The target: two ranks with a global batch of 4 (2 a rank) and one process with
// --batch 4 --accumulate 2 see the same micro-batches, so after 20 steps their weights agree.
TEST_F(DistributedCli, TwoRanksMatchOneAccumulatingProcess) {
  // 8 images, batch 4: 2 steps an epoch, 10 epochs.
  const std::vector<std::string> recipe{"--batch", "4", "--epochs", "10", "--monitor-every", "100",
                                        "--checkpoint-every", "0"};
  const auto t0 = Clock::now();
  auto ranks = RunRanks(dir_.path(), Args(data_, dir_.path() / "dp.pt", recipe), Args(data_, dir_.path() / "dp.pt", recipe));
  const double dp_s = std::chrono::duration<double>(Clock::now() - t0).count();
  ASSERT_EQ(ranks[0]->code, 0) << ranks[0]->Err();
  ASSERT_EQ(ranks[1]->code, 0) << ranks[1]->Err();
  EXPECT_EQ(ranks[1]->Err(), "");  // rank 1 prints nothing
  std::vector<std::string> acc = recipe;
  acc.insert(acc.end(), {"--accumulate", "2"});
  auto one = RunOne(dir_.path(), Args(data_, dir_.path() / "acc.pt", acc));
  ASSERT_EQ(one->code, 0) << one->Err();
  const nets::LoadedCheckpoint c = nets::LoadCheckpoint(dir_.path() / "dp.pt");
  ASSERT_TRUE(c.state.has_value());
  EXPECT_EQ(c.state->step, 20);
  const Diff d = WeightDiff(dir_.path() / "dp.pt", dir_.path() / "acc.pt");
  std::printf("[ 2 ranks vs --accumulate 2 ] max |dw| %.3g, max |w| %.3g, relative %.3g; 2 ranks took %.1f s\n",
              d.max_abs, d.max_ref, d.relative(), dp_s);
  EXPECT_LT(d.relative(), 1e-5);
  // The loss history is the same too (the ranks' losses are averaged as the micro-batches').
  const nets::LoadedCheckpoint a = nets::LoadCheckpoint(dir_.path() / "acc.pt");
  ASSERT_EQ(c.state->history.size(), a.state->history.size());
  EXPECT_NEAR(c.state->history.back().loss.total, a.state->history.back().loss.total,
              1e-5 * std::abs(a.state->history.back().loss.total));
}

// torchrun's path to the executable, or "" when it is not installed (python3-torch ships it).
std::string Torchrun() {
  for (const char* dir : {"/usr/bin", "/usr/local/bin"}) {
    const std::string p = std::string(dir) + "/torchrun";
    if (::access(p.c_str(), X_OK) == 0) return p;
  }
  return "";
}

// The launcher: `torchrun --standalone --nproc_per_node 2 --no_python graspkit-lab train`
// (torchrun's agent hosts the store); without torchrun, the same environment by hand, so that the
// test never skips. Either way the weights are the accumulating process's.
TEST_F(DistributedCli, TorchrunLaunchesTwoRanksThatMatchOneAccumulatingProcess) {
  const std::vector<std::string> recipe{"--batch", "4", "--epochs", "3", "--monitor-every", "100",
                                        "--checkpoint-every", "0"};
  const std::string torchrun = Torchrun();
  if (torchrun.empty()) {
    std::printf("[ torchrun is not installed: the ranks are started by hand ]\n");
    auto ranks = RunRanks(dir_.path(), Args(data_, dir_.path() / "dp.pt", recipe), Args(data_, dir_.path() / "dp.pt", recipe));
    ASSERT_EQ(ranks[0]->code, 0) << ranks[0]->Err();
    ASSERT_EQ(ranks[1]->code, 0) << ranks[1]->Err();
  } else {
    // torchrun 1.13 (Debian's) spells its options with underscores (2.x takes both), and on
    // Python 3.11 it fails at start with its default "0" redirects: "2" (stderr teed) works.
    auto run = Start(Args(data_, dir_.path() / "dp.pt", recipe), {{"OMP_NUM_THREADS", "1"}},
                     (dir_.path() / "torchrun.err").string(),
                     {torchrun, "--standalone", "--nproc_per_node", "2", "--redirects", "2", "--tee", "2", "--no_python"});
    ASSERT_TRUE(run->Wait(180)) << run->Err();
    ASSERT_EQ(run->code, 0) << run->Err();
  }
  std::vector<std::string> acc = recipe;
  acc.insert(acc.end(), {"--accumulate", "2"});
  auto one = RunOne(dir_.path(), Args(data_, dir_.path() / "acc.pt", acc));
  ASSERT_EQ(one->code, 0) << one->Err();
  const Diff d = WeightDiff(dir_.path() / "dp.pt", dir_.path() / "acc.pt");
  EXPECT_LT(d.relative(), 1e-5);
}

// The lab's k-fold training runs each fold data-parallel: two ranks write the same folds as one
// process with --accumulate 2, and rank 1 writes and prints nothing.
TEST_F(DistributedCli, FoldsTrainDataParallel) {
  auto folds = [&](const std::string& work, std::vector<std::string> extra) {
    std::vector<std::string> a{"eval", "--data", data_.string(), "--folds", "2", "--work", (dir_.path() / work).string(),
                               "--batch", "2", "--epochs", "2", "--monitor-every", "100", "--json"};
    a.insert(a.end(), kTiny.begin(), kTiny.end());
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };
  auto ranks = RunRanks(dir_.path(), folds("dp", {}), folds("dp", {}));
  ASSERT_EQ(ranks[0]->code, 0) << ranks[0]->Err();
  ASSERT_EQ(ranks[1]->code, 0) << ranks[1]->Err();
  EXPECT_EQ(ranks[1]->Err(), "");
  auto one = RunOne(dir_.path(), folds("acc", {"--accumulate", "2"}));
  ASSERT_EQ(one->code, 0) << one->Err();
  for (int f = 0; f < 2; ++f) {
    const std::string ckpt = "fold" + std::to_string(f) + ".pt";
    const Diff d = WeightDiff(dir_.path() / "dp" / ckpt, dir_.path() / "acc" / ckpt);
    EXPECT_LT(d.relative(), 1e-5) << ckpt;
    EXPECT_TRUE(std::filesystem::exists(dir_.path() / "dp" / ("fold" + std::to_string(f) + ".json")));
  }
}

// --accumulate 1 is the run without the option, weight for weight.
TEST_F(DistributedCli, AccumulateOneIsTheRunWithoutIt) {
  const std::vector<std::string> recipe{"--batch", "2", "--epochs", "2", "--monitor-every", "100"};
  auto plain = RunOne(dir_.path(), Args(data_, dir_.path() / "plain.pt", recipe));
  ASSERT_EQ(plain->code, 0) << plain->Err();
  std::vector<std::string> k1 = recipe;
  k1.insert(k1.end(), {"--accumulate", "1"});
  auto one = RunOne(dir_.path(), Args(data_, dir_.path() / "k1.pt", k1));
  ASSERT_EQ(one->code, 0) << one->Err();
  const Diff d = WeightDiff(dir_.path() / "plain.pt", dir_.path() / "k1.pt");
  EXPECT_EQ(d.max_abs, 0.0);
  // K must divide the batch: a one-line usage error.
  std::vector<std::string> bad = recipe;
  bad.insert(bad.end(), {"--accumulate", "3"});
  auto e = RunOne(dir_.path(), Args(data_, dir_.path() / "bad.pt", bad));
  EXPECT_EQ(e->code, 2);
  EXPECT_TRUE(OneErrorLine(e->Err(), "accumulate_steps: expected a divisor of batch_size 2, got 3")) << e->Err();
}

// A rank killed mid-run: the other names it within 60 s and exits non-zero, the checkpoint is
// intact, and both ranks resumed finish with the uninterrupted run's weights.
TEST_F(DistributedCli, KilledRankIsNamedAndTheRunResumesToTheSameWeights) {
  const std::vector<std::string> recipe{"--batch", "4", "--epochs", "12", "--monitor-every", "100",
                                        "--checkpoint-every", "1"};
  auto whole = RunRanks(dir_.path(), Args(data_, dir_.path() / "whole.pt", recipe),
                        Args(data_, dir_.path() / "whole.pt", recipe));
  ASSERT_EQ(whole[0]->code, 0) << whole[0]->Err();
  ASSERT_EQ(whole[1]->code, 0) << whole[1]->Err();

  const std::filesystem::path ckpt = dir_.path() / "cut.pt";
  const int port = FreePort();
  auto r0 = Start(Args(data_, ckpt, recipe), RankEnv(0, 2, port, 30), (dir_.path() / "cut0.err").string());
  auto r1 = Start(Args(data_, ckpt, recipe), RankEnv(1, 2, port, 30), (dir_.path() / "cut1.err").string());
  // Kill rank 1 once a few steps are checkpointed.
  const auto deadline = Clock::now() + std::chrono::seconds(90);
  while (Clock::now() < deadline) {
    std::error_code ec;
    if (std::filesystem::exists(ckpt, ec)) {
      try {
        if (nets::LoadCheckpoint(ckpt).state->step >= 4) break;
      } catch (const std::exception&) {
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  r1->Kill();
  const auto killed = Clock::now();
  ASSERT_TRUE(r0->Wait(60)) << "rank 0 did not stop within 60 s of rank 1's death";
  const double report_s = std::chrono::duration<double>(Clock::now() - killed).count();
  std::printf("[ killed rank ] rank 0 stopped %.1f s after rank 1 was killed\n", report_s);
  EXPECT_EQ(r0->code, 1);
  EXPECT_TRUE(OneErrorLine(r0->Err(), "lost rank 1")) << r0->Err();
  const nets::LoadedCheckpoint cut = nets::LoadCheckpoint(ckpt);  // intact: it loads
  ASSERT_TRUE(cut.state.has_value());
  EXPECT_GE(cut.state->step, 4);
  EXPECT_LT(cut.state->step, 24);

  std::vector<std::string> resume = recipe;
  resume.push_back("--resume");
  auto rest = RunRanks(dir_.path(), Args(data_, ckpt, resume), Args(data_, ckpt, resume));
  ASSERT_EQ(rest[0]->code, 0) << rest[0]->Err();
  ASSERT_EQ(rest[1]->code, 0) << rest[1]->Err();
  EXPECT_EQ(nets::LoadCheckpoint(ckpt).state->step, 24);
  const Diff d = WeightDiff(ckpt, dir_.path() / "whole.pt");
  EXPECT_LE(d.relative(), 1e-6) << "max |dw| " << d.max_abs;
}

// Ctrl-C on one rank stops both at the same iteration, with rank 0's checkpoint (exit 130 each).
TEST_F(DistributedCli, InterruptOnOneRankStopsBothAtTheSameIteration) {
  const std::vector<std::string> recipe{"--batch", "4", "--epochs", "200", "--monitor-every", "1000",
                                        "--checkpoint-every", "0"};
  const std::filesystem::path ckpt = dir_.path() / "int.pt";
  const int port = FreePort();
  auto r0 = Start(Args(data_, ckpt, recipe), RankEnv(0, 2, port, 30), (dir_.path() / "int0.err").string());
  auto r1 = Start(Args(data_, ckpt, recipe), RankEnv(1, 2, port, 30), (dir_.path() / "int1.err").string());
  const auto deadline = Clock::now() + std::chrono::seconds(60);
  while (Clock::now() < deadline && !std::filesystem::exists(ckpt)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_TRUE(std::filesystem::exists(ckpt)) << r0->Err();
  kill(r1->pid, SIGINT);
  ASSERT_TRUE(r0->Wait(60));
  ASSERT_TRUE(r1->Wait(60));
  EXPECT_EQ(r0->code, 130) << r0->Err();
  EXPECT_EQ(r1->code, 130) << r1->Err();
  const nets::LoadedCheckpoint c = nets::LoadCheckpoint(ckpt);
  ASSERT_TRUE(c.state.has_value());
  EXPECT_FALSE(c.state->finished);
  EXPECT_LT(c.state->step, 400);
}

TEST_F(DistributedCli, BadEnvironmentIsAOneLineUsageError) {
  const auto args = Args(data_, dir_.path() / "m.pt", {"--epochs", "1"});
  Env env = RankEnv(0, 2, FreePort());
  env["WORLD_SIZE"] = "0";
  auto p = RunOne(dir_.path(), args, env, 30);
  EXPECT_EQ(p->code, 2);
  EXPECT_TRUE(OneErrorLine(p->Err(), "WORLD_SIZE: expected an integer ≥ 1, got \"0\"")) << p->Err();
  env = RankEnv(2, 2, FreePort());
  p = RunOne(dir_.path(), args, env, 30);
  EXPECT_EQ(p->code, 2);
  EXPECT_TRUE(OneErrorLine(p->Err(), "RANK: expected 0..1 (WORLD_SIZE=2), got \"2\"")) << p->Err();
  EXPECT_FALSE(std::filesystem::exists(dir_.path() / "m.pt"));
}

TEST_F(DistributedCli, PortInUseOnRankZero) {
  const int s = socket(AF_INET, SOCK_STREAM, 0);
  int one = 1;
  setsockopt(s, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_ANY);
  a.sin_port = 0;
  ASSERT_EQ(bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  ASSERT_EQ(listen(s, 4), 0);
  socklen_t len = sizeof a;
  getsockname(s, reinterpret_cast<sockaddr*>(&a), &len);
  const int port = ntohs(a.sin_port);
  auto p = RunOne(dir_.path(), Args(data_, dir_.path() / "m.pt", {"--epochs", "1"}), RankEnv(0, 2, port, 5), 30);
  close(s);
  EXPECT_EQ(p->code, 1);
  EXPECT_TRUE(OneErrorLine(p->Err(), "cannot host the rendezvous on MASTER_PORT " + std::to_string(port))) << p->Err();
}

TEST_F(DistributedCli, UnreachableMasterTimesOutNamingIt) {
  const int port = FreePort();  // closed: nobody listens
  const auto t0 = Clock::now();
  auto p = RunOne(dir_.path(), Args(data_, dir_.path() / "m.pt", {"--epochs", "1"}), RankEnv(1, 2, port, 3), 40);
  const double s = std::chrono::duration<double>(Clock::now() - t0).count();
  EXPECT_EQ(p->code, 1);
  EXPECT_TRUE(OneErrorLine(p->Err(), "cannot reach the rendezvous at MASTER_ADDR:MASTER_PORT 127.0.0.1:" +
                                         std::to_string(port) + " within 3 s"))
      << p->Err();
  EXPECT_LT(s, 30.0);
}

TEST_F(DistributedCli, RanksWithOtherOptionsOrDataRefuseToStart) {
  const std::vector<std::string> recipe{"--batch", "4", "--epochs", "1"};
  std::vector<std::string> other = recipe;
  other.insert(other.end(), {"--lr", "0.02"});
  auto ranks = RunRanks(dir_.path(), Args(data_, dir_.path() / "m.pt", recipe), Args(data_, dir_.path() / "m.pt", other),
                        60, 10);
  for (int r = 0; r < 2; ++r) {
    EXPECT_EQ(ranks[r]->code, 1);
    EXPECT_TRUE(OneErrorLine(ranks[r]->Err(), "rank 1 was started with other training options than rank 0 (train.lr: 0.01 vs 0.02"))
        << ranks[r]->Err();
  }
  // Rank 1 on a copy of the data with one image changed.
  const std::filesystem::path copy = dir_.path() / "copy";
  std::filesystem::copy(data_, copy);
  cv::imwrite((copy / (SampleName(103) + "r.png")).string(), cv::Mat(48, 64, CV_8UC3, cv::Scalar(1, 2, 3)));
  ranks = RunRanks(dir_.path(), Args(data_, dir_.path() / "m.pt", recipe), Args(copy, dir_.path() / "m.pt", recipe), 60, 10);
  for (int r = 0; r < 2; ++r) {
    EXPECT_EQ(ranks[r]->code, 1);
    EXPECT_TRUE(OneErrorLine(ranks[r]->Err(), "rank 1 was started on other data than rank 0")) << ranks[r]->Err();
  }
  EXPECT_FALSE(std::filesystem::exists(dir_.path() / "m.pt"));
}

// A cross-check by hand: GRASPKIT_COMPARE_A and GRASPKIT_COMPARE_B name two checkpoints (say one
// trained by an older graspkit) whose weights must be identical; skipped without them.
TEST(DistributedCliByHand, CheckpointsFromTheEnvironmentHaveEqualWeights) {
  const char* a = std::getenv("GRASPKIT_COMPARE_A");
  const char* b = std::getenv("GRASPKIT_COMPARE_B");
  if (!a || !b) GTEST_SKIP() << "set GRASPKIT_COMPARE_A and GRASPKIT_COMPARE_B";
  const Diff d = WeightDiff(a, b);
  EXPECT_EQ(d.max_abs, 0.0) << "relative " << d.relative();
}

}  // namespace
}  // namespace graspkit::test
