#include "graspkit/vision/gnuplot.h"

#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <random>

#include "graspkit/core/error.h"
#include "graspkit/core/file_io.h"

namespace graspkit {
namespace fs = std::filesystem;

std::string ShellQuote(const std::string& text) {
  std::string q = "'";
  for (const char c : text) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

ScratchDir::ScratchDir() {
  std::random_device rd;
  path_ = fs::temp_directory_path() / ("graspkit-" + std::to_string(rd()) + std::to_string(rd()));
  fs::create_directories(path_);
}

ScratchDir::~ScratchDir() {
  std::error_code ec;
  fs::remove_all(path_, ec);
}

void RunGnuplot(const GnuplotJob& job) {
  ScratchDir scratch;
  for (const auto& [name, contents] : job.inputs) WriteFileAtomic(scratch.path() / name, contents);
  WriteFileAtomic(scratch.path() / "plot.gp", job.script);
  const fs::path log = scratch.path() / "gnuplot.log";
  const std::string cmd = "cd " + ShellQuote(scratch.path().string()) + " && gnuplot plot.gp >" +
                          ShellQuote(log.string()) + " 2>&1";
  const int rc = std::system(cmd.c_str());
  std::string first_line;
  {
    std::ifstream in(log);
    while (first_line.empty() && std::getline(in, first_line)) {
    }
  }
  if (rc != 0) {
    const bool missing = WIFEXITED(rc) && WEXITSTATUS(rc) == 127;
    throw DataError(missing ? std::string("gnuplot is not installed (Debian package gnuplot-nox)")
                            : "gnuplot failed: " + (first_line.empty() ? "exit status " + std::to_string(rc)
                                                                       : OneLine(first_line)));
  }
  for (const auto& [name, dest] : job.outputs) {
    std::error_code ec;
    GRASPKIT_CHECK_DATA(fs::is_regular_file(scratch.path() / name, ec), "gnuplot did not write ", name,
                        first_line.empty() ? "" : ": " + OneLine(first_line));
  }
  for (const auto& [name, dest] : job.outputs) {
    WriteFileAtomic(dest, ReadFileToString(scratch.path() / name));
  }
}

}  // namespace graspkit
