#pragma once
/// @file
/// Plots through gnuplot (Debian's gnuplot-nox), run as a separate process in a private scratch
/// folder: the benchmark figures (paper Figs 10-13) and the torque-over-time plot (Fig 14).

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace graspkit {

/// A private folder under the system temp dir, removed with everything in it at scope exit.
class ScratchDir {
 public:
  /// @throws std::filesystem::filesystem_error when the folder cannot be made.
  ScratchDir();
  ~ScratchDir();
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

/// A gnuplot run in a scratch folder (its working directory): the inputs are written there
/// first, the script writes its outputs there under relative names, and on success each output
/// is moved atomically to its destination. gnuplot's own messages never reach the terminal.
struct GnuplotJob {
  std::string script;
  std::vector<std::pair<std::string, std::string>> inputs;             ///< File name → contents.
  std::vector<std::pair<std::string, std::filesystem::path>> outputs;  ///< File name → destination.
};

/// @throws DataError with gnuplot's first message line when it is missing or fails, or when an
///   output was not produced; no destination is touched then.
void RunGnuplot(const GnuplotJob& job);

/// `text` quoted for /bin/sh.
std::string ShellQuote(const std::string& text);

}  // namespace graspkit
