#pragma once
// Runs the graspkit executable and captures its exit code and output.
#include <array>
#include <cstdio>
#include <string>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <regex>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace graspkit::test {

struct RunResult {
  int code = -1;
  std::string out;  // stdout
  std::string err;  // stderr
  nlohmann::json json() const { return nlohmann::json::parse(out); }
};

// Runs `EXE ARGS` through the shell; ARGS is shell-quoted by the caller.
inline RunResult RunExecutable(const std::string& exe, const std::string& args) {
  char err_template[] = "/tmp/graspkit-cli-stderr-XXXXXX";
  const int fd = mkstemp(err_template);
  if (fd >= 0) close(fd);
  const std::string err_file = err_template;
  const std::string cmd = "'" + exe + "' " + args + " 2>'" + err_file + "'";
  RunResult r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (FILE* e = std::fopen(err_file.c_str(), "r")) {
    while ((n = fread(buf.data(), 1, buf.size(), e)) > 0) r.err.append(buf.data(), n);
    std::fclose(e);
  }
  std::remove(err_file.c_str());
  return r;
}

// `graspkit ARGS`, the product.
inline RunResult RunGraspkit(const std::string& args) { return RunExecutable(GRASPKIT_EXE, args); }

#ifdef GRASPKIT_LAB_EXE
// `graspkit-lab ARGS`, the research protocol.
inline RunResult RunLab(const std::string& args) { return RunExecutable(GRASPKIT_LAB_EXE, args); }
#endif

inline std::string Quote(const std::string& s) { return "'" + s + "'"; }

// The failure contract of every command: exit `code`, and exactly one line on stderr,
// "graspkit: error: ..." (or "graspkit-lab: error: ..."), that contains `needle`.
inline void ExpectOneLineError(const RunResult& r, int code, const std::string& needle) {
  EXPECT_EQ(r.code, code) << r.err;
  EXPECT_TRUE(r.err.rfind("graspkit: error: ", 0) == 0 || r.err.rfind("graspkit-lab: error: ", 0) == 0) << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << "expected \"" << needle << "\" in: " << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

// A command's --help: its lines, and the options CLI11 lists (an entry starts with "-" after the
// indent), -h/--help not counted. Every command's help fits one screen: 40 lines, 15 options.
struct HelpSize {
  int lines = 0, options = 0;
};
inline HelpSize MeasureHelp(const std::string& help) {
  HelpSize s;
  std::istringstream in(help);
  std::string line;
  const std::regex option("^\\s+-");
  while (std::getline(in, line)) {
    ++s.lines;
    if (std::regex_search(line, option) && line.find("-h,--help") == std::string::npos) ++s.options;
  }
  return s;
}

}  // namespace graspkit::test
