#pragma once
/// @file
/// Where the detector's checkpoint is found when the caller names none: the default-model search
/// shared by the command line, the pipeline and the simulator's detector.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace graspkit::nets {

/// The places ResolveModelPath looks, in order. DefaultModelSearch() fills them from the process.
struct ModelSearch {
  /// An explicit choice (e.g. a --model flag): returned as it is, unchecked, when not empty.
  std::filesystem::path explicit_model;
  /// The value of $GRASPKIT_MODEL; unset or empty: skipped. When set it must name a regular file.
  std::optional<std::string> env_model;
  /// Candidates tried in order after the environment; the first regular file wins.
  std::vector<std::filesystem::path> candidates;
};

/// The search for `flag`: `flag`, then $GRASPKIT_MODEL, then
/// <executable>/../share/graspkit/models/default.pt (an installed program, found through
/// /proc/self/exe), then <source tree>/models/default.pt (a build tree).
ModelSearch DefaultModelSearch(const std::string& flag);

/// The first model in `search`'s order (see ModelSearch).
/// @throws graspkit::DataError "GRASPKIT_MODEL=<value>: no such file" when the environment names
///   a missing file, or "no model given and no default model found (tried $GRASPKIT_MODEL and
///   <candidates>); pass --model or train one with `graspkit train`" when nothing is found.
std::filesystem::path ResolveModelPath(const ModelSearch& search);

/// ResolveModelPath(DefaultModelSearch(flag)).
/// @throws graspkit::DataError as ResolveModelPath.
std::filesystem::path ResolveModelPath(const std::string& flag);

/// ResolveModelPath(flag), checked up front to be a regular file: the model of a command that
/// does other work before loading it (a scene built, a folder prepared).
/// @throws graspkit::DataError as ResolveModelPath, or "--model: no such model file: PATH".
std::filesystem::path ResolveModelFile(const std::string& flag);

}  // namespace graspkit::nets
