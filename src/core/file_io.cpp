#include "graspkit/core/file_io.h"

#include <fstream>
#include <sstream>

#include "graspkit/core/error.h"

namespace graspkit {

std::string ReadFileToString(const std::filesystem::path& path) {
  std::error_code ec;
  GRASPKIT_CHECK_DATA(std::filesystem::exists(path, ec), "file not found: ", path.string());
  GRASPKIT_CHECK_DATA(std::filesystem::is_regular_file(path, ec), "not a regular file: ", path.string());
  std::ifstream in(path, std::ios::binary);
  GRASPKIT_CHECK_DATA(in.good(), "cannot open ", path.string());
  std::ostringstream ss;
  ss << in.rdbuf();
  // rdbuf() of an empty file sets failbit on `ss`; a read error sets badbit on `in`.
  GRASPKIT_CHECK_DATA(!in.bad(), "read error in ", path.string());
  return ss.str();
}

}  // namespace graspkit
