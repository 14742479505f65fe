// `graspkit ik` and `graspkit bench ik` end to end: exit codes 0/1/2, one-line errors, JSON.
#include <sys/wait.h>

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace {

struct Outcome {
  int code = -1;
  std::string out;  // stdout
  std::string err;  // stderr
};

// Runs the graspkit executable with `args` (shell syntax), capturing both streams.
Outcome Graspkit(const std::string& args) {
  const std::filesystem::path err_file =
      std::filesystem::temp_directory_path() / ("graspkit_ik_cli_" + std::to_string(::getpid()) + ".err");
  const std::string cmd = std::string("'") + GRASPKIT_EXE + "' " + args + " 2>'" + err_file.string() + "'";
  Outcome r;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int status = ::pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (FILE* e = std::fopen(err_file.c_str(), "r")) {
    while ((n = std::fread(buf, 1, sizeof buf, e)) > 0) r.err.append(buf, n);
    std::fclose(e);
  }
  std::filesystem::remove(err_file);
  return r;
}

// One line, "graspkit: error: ..." containing `part`.
void ExpectOneLineError(const Outcome& r, const std::string& part) {
  EXPECT_EQ(r.err.rfind("graspkit: error: ", 0), 0u) << r.err;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;
  EXPECT_NE(r.err.find(part), std::string::npos) << r.err;
}

TEST(IkCli, EverySolverReachesAReachablePose) {
  // FK of q = (0.3, −1.2, 1.4, −0.6, 1.1, 0.4) on the UR5, rounded to 1e-9; Newton starts
  // near it (--current).
  for (const char* solver : {"analytic", "ga-newton", "newton"}) {
    const Outcome r =
        Graspkit(std::string("ik --robot ur5 --pose \"-0.570848147 -0.329913205 0.348731564 1.209041652 "
                             "-0.197259867 -0.691941687\" --json --seed 3 --solver ") +
                 solver + " --current \"0.2 -1.1 1.3 -0.5 1.0 0.5\"");
    ASSERT_EQ(r.code, 0) << solver << ": " << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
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
    }
  }
}

TEST(IkCli, TextOutputAndDegrees) {
  const Outcome r = Graspkit("ik --pose \"0.4 0.2 0.3 180 0 0\" --degrees");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("success"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("(deg)"), std::string::npos) << r.out;
}

TEST(IkCli, UnreachablePoseExitsOneWithTheReason) {
  const Outcome r = Graspkit("ik --pose \"2 0 0.3 0 0 0\" --json");
  EXPECT_EQ(r.code, 1);
  ExpectOneLineError(r, "unreachable");
  const nlohmann::json j = nlohmann::json::parse(r.out);  // the result is still printed
  EXPECT_FALSE(j["success"].get<bool>());
  EXPECT_EQ(j["status"], "unreachable");
  const Outcome a = Graspkit("ik --pose \"2 0 0.3 0 0 0\" --solver analytic");
  EXPECT_EQ(a.code, 1);
  ExpectOneLineError(a, "no IK solution");
}

TEST(IkCli, BadInputExitsTwo) {
  const Outcome few = Graspkit("ik --pose \"0.4 0.2 0.3 0 0\"");
  EXPECT_EQ(few.code, 2);
  ExpectOneLineError(few, "--pose expects 6 numbers");
  const Outcome word = Graspkit("ik --pose \"0.4 0.2 zero 0 0 0\"");
  EXPECT_EQ(word.code, 2);
  ExpectOneLineError(word, "\"zero\" is not a number");
  const Outcome robot = Graspkit("ik --robot ur10 --pose \"0.4 0.2 0.3 0 0 0\"");
  EXPECT_EQ(robot.code, 2);
  ExpectOneLineError(robot, "unknown robot 'ur10'");
  const Outcome solver = Graspkit("ik --pose \"0.4 0.2 0.3 0 0 0\" --solver magic");
  EXPECT_EQ(solver.code, 2);
  ExpectOneLineError(solver, "magic");
  const Outcome missing = Graspkit("ik --robot ur5");
  EXPECT_EQ(missing.code, 2);
  ExpectOneLineError(missing, "--pose");
  const Outcome current = Graspkit("ik --pose \"0.4 0.2 0.3 0 0 0\" --current \"0 0 0 0 0 9\"");
  EXPECT_EQ(current.code, 2);
  ExpectOneLineError(current, "outside the ur5 joint limits");
  const Outcome n = Graspkit("bench ik --n 0");
  EXPECT_EQ(n.code, 2);
  ExpectOneLineError(n, "--n");
  const Outcome unknown = Graspkit("bench ik --n 3 --solvers analytic,fast");
  EXPECT_EQ(unknown.code, 2);
  ExpectOneLineError(unknown, "fast");
  const Outcome plots = Graspkit("bench ik --n 3 --solvers analytic --plots /tmp/never");
  EXPECT_EQ(plots.code, 2);
  ExpectOneLineError(plots, "--plots needs");
}

TEST(IkCli, BenchJsonHasEverySolver) {
  const Outcome r = Graspkit("bench ik --n 12 --seed 5 --json --kdl-budget-ms 1");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["n"], 12);
  EXPECT_EQ(j["seed"], 5);
  std::vector<std::string> names;
  for (const auto& s : j["solvers"]) {
    names.push_back(s["name"]);
    for (const char* key : {"success_rate", "mean_ms", "median_ms", "p95_ms", "max_ms",
                            "max_position_error_m", "max_orientation_error_deg"}) {
      EXPECT_TRUE(s.contains(key)) << s["name"] << " lacks " << key;
    }
    if (s["name"] == "analytic" || s["name"] == "ga-newton") {
      EXPECT_EQ(s["success_rate"].get<double>(), 1.0) << s["name"];
      EXPECT_LT(s["max_position_error_m"].get<double>(), 1e-6);
      EXPECT_LT(s["max_orientation_error_deg"].get<double>(), 0.1);
    }
  }
  for (const char* want : {"analytic", "ga-newton", "ga", "kdl-nr-jl", "kdl-nr-jl-restarts"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), want), names.end()) << want;
  }
}

TEST(IkCli, BenchWritesTheFourPlots) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("graspkit_ik_plots_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  const Outcome r = Graspkit("bench ik --n 6 --solvers ga,ga-newton --plots '" + dir.string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f :
       {"fig10_ga_fitness.png", "fig11_ga_newton_error.png", "fig12_errors.png", "fig13_time.png"}) {
    EXPECT_GT(std::filesystem::file_size(dir / f), 1000u) << f;
  }
  std::filesystem::remove_all(dir);
  // A folder that cannot be created is a data error.
  const Outcome bad = Graspkit("bench ik --n 2 --solvers ga,ga-newton --plots /proc/graspkit_no/plots");
  EXPECT_EQ(bad.code, 1);
  ExpectOneLineError(bad, "cannot create the plot folder");
}

}  // namespace
