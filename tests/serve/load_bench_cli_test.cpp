// graspkit-lab bench serve with the server in a child process (graspkit/serve/load_bench.h
// ServerProcess): a tiny untrained-sized detector, a few calls, the child's own RSS and its clean
// exit on SIGTERM; a corrupt model's start-up failure as one line.
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "cli/cli_util.h"
#include "test_util.h"

namespace graspkit::test {
namespace {

namespace fs = std::filesystem;

TEST(BenchServeCli, ServerInAChildProcessAnswersAndStopsCleanly) {
  TempDir dir;
  for (int id = 100; id < 104; ++id) WriteSample(dir.path(), id, true);
  const std::string model = (dir.path() / "tiny.pt").string();
  const RunResult train = RunLab("train --data " + Quote(dir.path().string()) + " -o " + Quote(model) +
                                 " --epochs 1 --width 0.125 --channels 16 --head-hidden 16 --input 64x64 --batch 2"
                                 " --threads 1 --seed 3 -q");
  ASSERT_EQ(train.code, 0) << train.err;
  const std::string image = (dir.path() / "pcd0100r.png").string();
  const std::string log = (dir.path() / "serve.log").string();
  const RunResult r = RunLab("bench serve --process --graspkit " + Quote(GRASPKIT_EXE) + " --model " + Quote(model) +
                             " --image " + Quote(image) + " --clients 2 --requests 6 --warmup 2 --threads 1 --server-log " +
                             Quote(log) + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = r.json();
  EXPECT_EQ(j["by_status"], nlohmann::json({{"OK", 6}})) << j.dump();
  EXPECT_EQ(j["server"].get<std::string>().rfind("child process ", 0), 0u) << j.dump();
  EXPECT_EQ(j["server_exit"], 0) << j.dump();
  EXPECT_EQ(j["model"], "tiny.pt") << j.dump();
  for (const char* k : {"rss_start_mb", "rss_before_mb", "rss_after_mb"}) EXPECT_GT(j[k].get<double>(), 10.0) << k;
  std::ifstream in(log);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("SIGTERM: stopping"), std::string::npos) << text;
  EXPECT_NE(text.find("Detect OK"), std::string::npos) << text;

  std::ofstream(dir.path() / "corrupt.pt") << "not a checkpoint";
  ExpectOneLineError(RunLab("bench serve --process --graspkit " + Quote(GRASPKIT_EXE) + " --model " +
                            Quote((dir.path() / "corrupt.pt").string()) + " --requests 1"),
                     1, "exited with status 1 before it listened");
}

}  // namespace
}  // namespace graspkit::test
