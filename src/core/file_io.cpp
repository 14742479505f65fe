#include "graspkit/core/file_io.h"

#include <fcntl.h>
#include <unistd.h>

#include <fstream>
#include <random>
#include <sstream>

#include "graspkit/core/error.h"

namespace graspkit {
namespace fs = std::filesystem;

std::string ReadFileToString(const fs::path& path) {
  std::error_code ec;
  GRASPKIT_CHECK_DATA(fs::exists(path, ec), "file not found: ", path.string());
  GRASPKIT_CHECK_DATA(fs::is_regular_file(path, ec), "not a regular file: ", path.string());
  std::ifstream in(path, std::ios::binary);
  GRASPKIT_CHECK_DATA(in.good(), "cannot open ", path.string());
  std::ostringstream ss;
  ss << in.rdbuf();
  // rdbuf() of an empty file sets failbit on `ss`; a read error sets badbit on `in`.
  GRASPKIT_CHECK_DATA(!in.bad(), "read error in ", path.string());
  return ss.str();
}

namespace {
fs::path TempPathBeside(const fs::path& path) {
  fs::path tmp = path;
  tmp += ".tmp-" + std::to_string(std::random_device{}());
  return tmp;
}
}  // namespace

void WriteFileAtomic(const fs::path& path, const std::function<void(const fs::path& tmp)>& write) {
  const fs::path tmp = TempPathBeside(path);
  std::error_code ec;
  try {
    write(tmp);
  } catch (...) {
    fs::remove(tmp, ec);
    throw;
  }
  fs::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw DataError("cannot write " + path.string() + ": " + ec.message());
  }
}

void WriteFileAtomic(const fs::path& path, const std::string& bytes) {
  WriteFileAtomic(path, [&](const fs::path& tmp) {
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    GRASPKIT_CHECK_DATA(fd >= 0, "cannot write ", path.string());
    size_t done = 0;
    bool ok = true;
    while (ok && done < bytes.size()) {
      const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
      ok = n > 0;
      if (ok) done += static_cast<size_t>(n);
    }
    ok = ok && ::fsync(fd) == 0;
    ok = (::close(fd) == 0) && ok;
    GRASPKIT_CHECK_DATA(ok, "cannot write ", path.string());
  });
}

}  // namespace graspkit
