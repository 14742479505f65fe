// graspkit serve and detect-remote as executables on loopback: the help, a corrupt model at
// start-up, detect-remote against a local detect on the built-in scene, a token, a server killed
// and restarted, and SIGTERM's clean exit.
#include <signal.h>
#include <sys/wait.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "cli/child_process.h"
#include "cli/cli_util.h"
#include "graspkit/config/json_config.h"
#include "graspkit/vision/synthetic_scene.h"
#include "test_util.h"

namespace graspkit::test {
namespace {

namespace fs = std::filesystem;

// `graspkit serve ARGS`, its stderr read as it runs.
class Server {
 public:
  explicit Server(const std::vector<std::string>& args) : child_(GRASPKIT_EXE, WithServe(args)) {}
  // The port from "listening on ..., port N", or 0 when it exits or 120 s pass first.
  int Port() {
    const std::regex port("port ([0-9]+)");
    std::smatch m;
    if (!child_.WaitForStderr([&](const std::string& err) { return std::regex_search(err, m, port); }, 120)) return 0;
    return std::stoi(m[1]);
  }
  void Signal(int sig) { child_.Signal(sig); }
  // Reads stderr to its end; the exit code (-1 for a signal).
  int Wait() {
    const int status = child_.Wait();
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  const std::string& err() const { return child_.err(); }

 private:
  static std::vector<std::string> WithServe(std::vector<std::string> args) {
    args.insert(args.begin(), "serve");
    return args;
  }
  ChildProcess child_;
};

TEST(ServeCli, HelpFitsOneScreen) {
  for (const char* c : {"serve", "detect-remote"}) {
    const RunResult r = RunGraspkit(std::string(c) + " --help");
    ASSERT_EQ(r.code, 0) << r.err;
    const HelpSize s = MeasureHelp(r.out);
    EXPECT_LE(s.lines, 40) << r.out;
    EXPECT_LE(s.options, 15) << r.out;
  }
}

TEST(ServeCli, BadStartUpIsOneLine) {
  TempDir dir;
  const std::string bad = (dir.path() / "bad.pt").string();
  std::ofstream(bad) << "not a checkpoint at all";
  ExpectOneLineError(RunGraspkit("serve --listen 127.0.0.1:0 --model " + Quote(bad)), 1, "bad.pt");
  ExpectOneLineError(RunGraspkit("serve --listen 127.0.0.1:0 --token-file /nonexistent/token"), 1, "/nonexistent/token");
  std::ofstream(dir.path() / "empty") << "\n";
  ExpectOneLineError(RunGraspkit("serve --listen 127.0.0.1:0 --token-file " + Quote((dir.path() / "empty").string())), 2,
                     "empty");
  ExpectOneLineError(RunGraspkit("serve --tls-cert c.pem"), 2, "--tls-key");
  ExpectOneLineError(RunGraspkit("serve --workers 0"), 2, "--workers");
}

// Every number of two detect --json outputs agrees to 1e-6 (times left out), every string is equal.
void ExpectSameResult(const nlohmann::json& a, const nlohmann::json& b, const std::string& where) {
  ASSERT_EQ(a.type(), b.type()) << where << ": " << a << " vs " << b;
  if (a.is_object()) {
    for (auto it = a.begin(); it != a.end(); ++it) {
      if (it.key() == "ms" || it.key() == "model_ms" || it.key() == "plan_ms") continue;
      ASSERT_TRUE(b.contains(it.key())) << where << "." << it.key();
      ExpectSameResult(it.value(), b[it.key()], where + "." + it.key());
    }
  } else if (a.is_array()) {
    ASSERT_EQ(a.size(), b.size()) << where;
    for (size_t i = 0; i < a.size(); ++i) ExpectSameResult(a[i], b[i], where + "[" + std::to_string(i) + "]");
  } else if (a.is_number()) {
    EXPECT_NEAR(a.get<double>(), b.get<double>(), 1e-6) << where;
  } else {
    EXPECT_EQ(a, b) << where;
  }
}

TEST(ServeCli, DetectRemoteEqualsDetectAndTheServerStopsCleanly) {
  const fs::path model = fs::path(GRASPKIT_SOURCE_DIR) / "models" / "default.pt";
  if (!fs::is_regular_file(model)) GTEST_SKIP() << "no shipped model at " << model;
  TempDir dir;
  const SyntheticScene scene = MakeSyntheticScene();
  const fs::path rgb = dir.path() / "rgb.png", depth = dir.path() / "depth.tiff";
  cv::imwrite(rgb.string(), scene.rgb);
  cv::imwrite(depth.string(), scene.depth);
  std::ofstream(dir.path() / "camera.json") << IntrinsicsToJson(scene.camera).dump();
  std::ofstream(dir.path() / "X_BC.json") << HandEyeToJson(scene.X_BC).dump();
  std::ofstream(dir.path() / "token") << "s3cret-token\n";
  const std::string inputs = Quote(rgb.string()) + " --depth " + Quote(depth.string()) + " --camera " +
                             Quote((dir.path() / "camera.json").string()) + " --hand-eye " +
                             Quote((dir.path() / "X_BC.json").string()) + " --robot ur5";
  const std::string token = " --token-file " + Quote((dir.path() / "token").string());
  int port = 0;
  {
    Server server({"--listen", "127.0.0.1:0", "--model", model.string(), "--token-file", (dir.path() / "token").string()});
    port = server.Port();
    ASSERT_GT(port, 0) << server.err();
    const std::string at = " --server 127.0.0.1:" + std::to_string(port);
    const RunResult local = RunGraspkit("detect " + inputs + " --model " + Quote(model.string()) + " --json");
    ASSERT_EQ(local.code, 0) << local.err;
    const RunResult remote = RunGraspkit("detect-remote " + inputs + at + token + " --json");
    ASSERT_EQ(remote.code, 0) << remote.err;
    const nlohmann::json l = local.json(), r = remote.json();
    ASSERT_FALSE(l["objects"].empty());
    ExpectSameResult(l["objects"], r["objects"], "objects");
    ExpectSameResult(l["grasps"], r["grasps"], "grasps");
    for (const char* key : {"object_source", "variant", "inference", "accurate", "tta", "zoom", "image"}) {
      EXPECT_EQ(l[key], r[key]) << key;
    }
    // The text too, but for the line of times.
    const RunResult local_text = RunGraspkit("detect " + inputs + " --model " + Quote(model.string()));
    const RunResult remote_text = RunGraspkit("detect-remote " + inputs + at + token);
    ASSERT_EQ(remote_text.code, 0) << remote_text.err;
    const std::regex times("[0-9.]+ ms");
    EXPECT_EQ(std::regex_replace(local_text.out, times, "T ms"), std::regex_replace(remote_text.out, times, "T ms"));
    ExpectOneLineError(RunGraspkit("detect-remote " + inputs + at), 1, "UNAUTHENTICATED");
    server.Signal(SIGTERM);
    EXPECT_EQ(server.Wait(), 0) << server.err();
    EXPECT_NE(server.err().find("SIGTERM: stopping"), std::string::npos) << server.err();
    EXPECT_NE(server.err().find("Detect OK"), std::string::npos) << server.err();
    EXPECT_NE(server.err().find("Detect UNAUTHENTICATED"), std::string::npos) << server.err();
    EXPECT_EQ(server.err().find("s3cret"), std::string::npos) << server.err();
  }
  // Killed: the client says so in one line; restarted on the same port, it answers again.
  const std::string at = " --server 127.0.0.1:" + std::to_string(port);
  {
    Server server({"--listen", "127.0.0.1:" + std::to_string(port), "--model", model.string()});
    ASSERT_EQ(server.Port(), port) << server.err();
    server.Signal(SIGKILL);
    server.Wait();
  }
  ExpectOneLineError(RunGraspkit("detect-remote " + inputs + at), 1, "UNAVAILABLE");
  Server again({"--listen", "127.0.0.1:" + std::to_string(port), "--model", model.string()});
  ASSERT_EQ(again.Port(), port) << again.err();
  EXPECT_EQ(RunGraspkit("detect-remote " + inputs + at).code, 0);
  again.Signal(SIGINT);
  EXPECT_EQ(again.Wait(), 0) << again.err();
}

}  // namespace
}  // namespace graspkit::test
