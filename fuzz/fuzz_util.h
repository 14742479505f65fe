#pragma once
// Shared by the libFuzzer targets: the expected outcomes of a bad input are graspkit::DataError
// (a file's contents) and std::invalid_argument (a caller's value); FUZZ_EXPECTED_ERRORS swallows
// exactly those, so anything else (another exception, a crash, a sanitizer report, a hang)
// surfaces as a finding.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "graspkit/core/error.h"

#define FUZZ_EXPECTED_ERRORS                  \
  catch (const ::graspkit::DataError&) {      \
  }                                           \
  catch (const std::invalid_argument&) {      \
  }

namespace graspkit::fuzz {

inline std::string AsText(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

// Aborts with a message: a property the API promises was broken (libFuzzer saves the input).
[[noreturn]] inline void Fail(const std::string& what) {
  std::fprintf(stderr, "fuzz property violated: %s\n", what.c_str());
  std::abort();
}

// A per-process scratch file for readers that take a path only; overwritten on every input.
inline const std::filesystem::path& ScratchFile(const std::string& suffix) {
  static const std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("graspkit-fuzz-" + std::to_string(::getpid()) + suffix);
  return path;
}

inline void WriteScratch(const std::filesystem::path& path, const std::uint8_t* data, std::size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!out) Fail("cannot write the scratch file " + path.string());
}

// Removes the scratch file when the process exits normally.
struct ScratchCleanup {
  std::filesystem::path path;
  ~ScratchCleanup() {
    std::error_code ec;
    std::filesystem::remove(path, ec);
  }
};

}  // namespace graspkit::fuzz
