// `graspkit ik` and `graspkit bench ik` end to end: exit codes 0/1/2, one-line errors, JSON, plots.
#include <stdlib.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli/cli_util.h"

namespace graspkit::test {
namespace {
namespace fs = std::filesystem;

const char* const kFigures[] = {"fig10_ga_fitness.png", "fig11_ga_newton_error.png", "fig12_errors.png",
                                "fig13_time.png"};
const char* const kPlotSources[] = {"fig10_ga_fitness.dat", "fig11_ga_newton_error.dat", "fig12_errors.dat",
                                    "fig13_time.dat", "plots.gp"};

bool HasGnuplot() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }

// The names of the solvers a `bench ik --json` run lists.
std::vector<std::string> SolverNames(const nlohmann::json& bench) {
  std::vector<std::string> names;
  for (const auto& s : bench["solvers"]) names.push_back(s["name"]);
  return names;
}

bool ListsKdl(const std::vector<std::string>& names) {
  return std::any_of(names.begin(), names.end(),
                     [](const std::string& n) { return n.rfind("kdl-", 0) == 0; });
}

const nlohmann::json* FindSolver(const nlohmann::json& bench, const std::string& name) {
  for (const auto& s : bench["solvers"]) {
    if (s["name"] == name) return &s;
  }
  return nullptr;
}

// A fresh folder under the temp dir, removed at scope exit.
class TempDir {
 public:
  explicit TempDir(const std::string& tag)
      : path_(fs::temp_directory_path() / ("graspkit_ik_cli_" + tag + "_" + std::to_string(::getpid()))) {
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

// Sets PATH for the commands this test starts; restores it at scope exit.
class ScopedPath {
 public:
  explicit ScopedPath(const std::string& path) : old_(std::getenv("PATH") ? std::getenv("PATH") : "") {
    ::setenv("PATH", path.c_str(), 1);
  }
  ~ScopedPath() { ::setenv("PATH", old_.c_str(), 1); }

 private:
  std::string old_;
};

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

TEST(IkCli, EverySolverReachesAReachablePose) {
  // FK of q = (0.3, −1.2, 1.4, −0.6, 1.1, 0.4) on the UR5, rounded to 1e-9; Newton starts
  // near it (--current).
  for (const char* solver : {"analytic", "ga-newton", "newton"}) {
    const RunResult r =
        RunGraspkit(std::string("ik --robot ur5 --pose \"-0.570848147 -0.329913205 0.348731564 1.209041652 "
                                "-0.197259867 -0.691941687\" --json --seed 3 --solver ") +
                    solver + " --current \"0.2 -1.1 1.3 -0.5 1.0 0.5\"");
    ASSERT_EQ(r.code, 0) << solver << ": " << r.err;
    const nlohmann::json j = r.json();
    EXPECT_TRUE(j["success"].get<bool>());
    EXPECT_EQ(j["solver"], solver);
    EXPECT_EQ(j["q_rad"].size(), 6u);
    EXPECT_LT(j["position_error_m"].get<double>(), 1e-6);
    EXPECT_LT(j["orientation_error_deg"].get<double>(), 0.1);
    if (std::string(solver) == "analytic") {
      EXPECT_GE(j["solutions_rad"].size(), 1u);
      EXPECT_LE(j["solutions_rad"].size(), 8u);
    } else {
      EXPECT_GE(j["newton_iterations"].get<int>(), 0);
      EXPECT_GE(j["newton_rejected_steps"].get<int>(), 0);
    }
  }
}

TEST(IkCli, TextOutputAndDegrees) {
  const RunResult r = RunGraspkit("ik --pose \"0.4 0.2 0.3 180 0 0\" --degrees");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("success"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("(deg)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("rejected"), std::string::npos) << r.out;
}

TEST(IkCli, UnreachablePoseExitsOneWithTheReason) {
  const RunResult r = RunGraspkit("ik --pose \"2 0 0.3 0 0 0\" --json");
  ExpectOneLineError(r, 1, "unreachable");
  const nlohmann::json j = r.json();  // the result is still printed
  EXPECT_FALSE(j["success"].get<bool>());
  EXPECT_EQ(j["status"], "unreachable");
  ExpectOneLineError(RunGraspkit("ik --pose \"2 0 0.3 0 0 0\" --solver analytic"), 1, "no IK solution");
}

TEST(IkCli, BadInputExitsTwo) {
  ExpectOneLineError(RunGraspkit("ik --pose \"0.4 0.2 0.3 0 0\""), 2, "--pose expects 6 numbers");
  ExpectOneLineError(RunGraspkit("ik --pose \"0.4 0.2 zero 0 0 0\""), 2, "\"zero\" is not a number");
  ExpectOneLineError(RunGraspkit("ik --robot ur10 --pose \"0.4 0.2 0.3 0 0 0\""), 2, "unknown robot 'ur10'");
  ExpectOneLineError(RunGraspkit("ik --pose \"0.4 0.2 0.3 0 0 0\" --solver magic"), 2, "magic");
  ExpectOneLineError(RunGraspkit("ik --robot ur5"), 2, "--pose");
  ExpectOneLineError(RunGraspkit("ik --pose \"0.4 0.2 0.3 0 0 0\" --current \"0 0 0 0 0 9\""), 2,
                     "outside the ur5 joint limits");
  ExpectOneLineError(RunLab("bench ik --n 0"), 2, "--n");
  ExpectOneLineError(RunLab("bench ik --n 3 --solvers analytic,fast"), 2, "fast");
  ExpectOneLineError(RunLab("bench ik --n 3 --solvers analytic --plots /tmp/never"), 2, "--plots needs");
  ExpectOneLineError(RunLab("bench ik --n 3 --max-rounds 0"), 2, "--max-rounds");
  ExpectOneLineError(RunLab("bench ik --n 3 --tabu-radius -1"), 2, "--tabu-radius");
}

TEST(IkCli, BenchJsonHasTheBuiltInSolvers) {
  const RunResult r = RunLab("bench ik --n 12 --seed 5 --json --kdl-budget-ms 1");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = r.json();
  EXPECT_EQ(j["n"], 12);
  EXPECT_EQ(j["seed"], 5);
  EXPECT_EQ(j["ga_newton"]["max_rounds"], 30);
  for (const auto& s : j["solvers"]) {
    for (const char* key : {"success_rate", "failures", "mean_ms", "median_ms", "p95_ms", "max_ms",
                            "max_position_error_m", "max_orientation_error_deg", "retimed_trials"}) {
      EXPECT_TRUE(s.contains(key)) << s["name"] << " lacks " << key;
    }
    if (s["name"] == "analytic" || s["name"] == "ga-newton") {
      EXPECT_EQ(s["success_rate"].get<double>(), 1.0) << s["name"];
      EXPECT_EQ(s["failures"].get<int>(), 0) << s["name"];
      EXPECT_LT(s["max_position_error_m"].get<double>(), 1e-6);
      EXPECT_LT(s["max_orientation_error_deg"].get<double>(), 0.1);
    }
  }
  const std::vector<std::string> names = SolverNames(j);
  for (const char* want : {"analytic", "ga-newton", "ga", "newton"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), want), names.end()) << want;
  }
  const nlohmann::json* gn = FindSolver(j, "ga-newton");
  ASSERT_NE(gn, nullptr);
  EXPECT_GE((*gn)["first_handover_failures"].get<int>(), 0);
  EXPECT_LE((*gn)["first_handover_failures"].get<int>(), 12);
  EXPECT_GE((*gn)["rounds_mean"].get<double>(), 1.0);
  EXPECT_LE((*gn)["rounds_max"].get<int>(), 30);
  EXPECT_GT((*gn)["ga_generations_per_round_mean"].get<double>(), 0.0);
  EXPECT_GT((*gn)["ga_evaluations_per_round_mean"].get<double>(), 0.0);
  EXPECT_LE((*gn)["newton_iterations_per_round_mean"].get<double>(), 25.0);
  EXPECT_GE((*gn)["newton_rejected_steps_per_round_mean"].get<double>(), 0.0);
  EXPECT_FALSE(FindSolver(j, "ga")->contains("first_handover_failures"));
}

TEST(IkCli, BenchWithOneRoundFailsExactlyTheFirstHandOverFailures) {
  const RunResult r = RunLab("bench ik --n 40 --seed 2 --solvers ga-newton --max-rounds 1 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = r.json();
  EXPECT_EQ(j["ga_newton"]["max_rounds"], 1);
  const nlohmann::json* gn = FindSolver(j, "ga-newton");
  ASSERT_NE(gn, nullptr);
  EXPECT_EQ((*gn)["rounds_max"], 1);
  EXPECT_EQ((*gn)["failures"], (*gn)["first_handover_failures"]);
}

TEST(IkCli, BenchJsonHasTheKdlSolvers) {
  const RunResult r = RunLab("bench ik --n 12 --seed 5 --json --kdl-budget-ms 1");
  ASSERT_EQ(r.code, 0) << r.err;
  const std::vector<std::string> names = SolverNames(r.json());
  if (!ListsKdl(names)) {
    ExpectOneLineError(RunLab("bench ik --n 3 --solvers kdl-nr-jl"), 2, "needs KDL");
    GTEST_SKIP() << "graspkit was built without orocos_kdl: bench ik lists no kdl-* solver";
  }
  for (const char* want : {"kdl-nr-jl", "kdl-nr-jl-restarts"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), want), names.end()) << want;
  }
}

TEST(IkCli, BenchWritesTheFourPlotsAndTheirSources) {
  if (!HasGnuplot()) GTEST_SKIP() << "gnuplot is not installed";
  const TempDir dir("plots");
  const RunResult r =
      RunLab("bench ik --n 6 --solvers ga,ga-newton --json --plots " + Quote(dir.path().string()));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");  // gnuplot's own messages stay out of our stderr
  EXPECT_EQ(r.json()["plots"].size(), 4u);
  for (const char* f : kFigures) EXPECT_GT(fs::file_size(dir.path() / f), 1000u) << f;
  for (const char* f : kPlotSources) EXPECT_GT(fs::file_size(dir.path() / f), 10u) << f;
  // Only the plot files: no temporaries left behind.
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 9);
  // Fig 11 lists accepted Newton iterates only: no iterate repeats the one before it, and a
  // hand-over takes at most newton.max_iterations (25) steps.
  std::istringstream fig11(ReadFile(dir.path() / "fig11_ga_newton_error.dat"));
  std::string line;
  std::vector<std::string> newton;
  while (std::getline(fig11, line)) {
    std::istringstream row(line);
    std::string it, fitness, phase;
    if (line.empty() || line[0] == '#' || !(row >> it >> fitness >> phase)) continue;
    if (phase == "1") newton.push_back(fitness);
  }
  ASSERT_GE(newton.size(), 1u);
  EXPECT_LE(newton.size(), 26u);
  for (std::size_t i = 1; i < newton.size(); ++i) EXPECT_NE(newton[i], newton[i - 1]) << "iterate " << i;
}

TEST(IkCli, GnuplotFailureIsOneLineAndLeavesThePlotFolderAlone) {
  const TempDir bin("fakebin");
  {
    std::ofstream gp(bin.path() / "gnuplot");
    gp << "#!/bin/sh\necho 'line 3: first complaint' >&2\necho 'line 4: second complaint' >&2\nexit 1\n";
  }
  fs::permissions(bin.path() / "gnuplot", fs::perms::owner_all);
  const TempDir dir("plots_fail");
  {
    std::ofstream old(dir.path() / "fig10_ga_fitness.png");
    old << "old";
  }
  const std::string old_path = std::getenv("PATH") ? std::getenv("PATH") : "";
  RunResult r;
  {
    const ScopedPath path(bin.path().string() + ":" + old_path);
    r = RunLab("bench ik --n 2 --solvers ga,ga-newton --plots " + Quote(dir.path().string()));
  }
  ExpectOneLineError(r, 1, "gnuplot failed: line 3: first complaint");
  EXPECT_EQ(r.err.find("second complaint"), std::string::npos) << r.err;
  // Nothing written, nothing replaced.
  EXPECT_EQ(ReadFile(dir.path() / "fig10_ga_fitness.png"), "old");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 1);
}

TEST(IkCli, MissingGnuplotIsOneLine) {
  const TempDir empty("nobin");
  const TempDir dir("plots_missing");
  RunResult r;
  {
    const ScopedPath path(empty.path().string());
    r = RunLab("bench ik --n 2 --solvers ga,ga-newton --plots " + Quote(dir.path().string()));
  }
  ExpectOneLineError(r, 1, "gnuplot is not installed");
  EXPECT_TRUE(fs::is_empty(dir.path()));
}

TEST(IkCli, UncreatablePlotFolderFailsBeforeTheBench) {
  ExpectOneLineError(RunLab("bench ik --n 2 --solvers ga,ga-newton --plots /proc/graspkit_no/plots"), 1,
                     "--plots: cannot create the folder /proc/graspkit_no/plots");
}

}  // namespace
}  // namespace graspkit::test
