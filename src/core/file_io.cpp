#include "graspkit/core/file_io.h"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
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
// NAME.tmp-<pid>-<random>: the pid tells RemoveStaleTemporaries whether the writer still lives.
fs::path TempPathBeside(const fs::path& path) {
  fs::path tmp = path;
  tmp += ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(std::random_device{}());
  return tmp;
}

bool AllDigits(const std::string& s) {
  return !s.empty() && s.find_first_not_of("0123456789") == std::string::npos;
}

// Whether the temporary `suffix` (what follows "NAME.tmp-") belongs to no running writer.
bool IsStale(const std::string& suffix, const fs::path& file) {
  const size_t dash = suffix.find('-');
  if (dash != std::string::npos) {
    const std::string pid = suffix.substr(0, dash);
    if (!AllDigits(pid) || !AllDigits(suffix.substr(dash + 1)) || pid.size() > 9) return false;
    const long p = std::stol(pid);
    return p > 0 && ::kill(static_cast<pid_t>(p), 0) != 0 && errno == ESRCH;
  }
  // The older NAME.tmp-<random> carries no pid: stale once nobody has written it for a while.
  if (!AllDigits(suffix)) return false;
  std::error_code ec;
  const auto modified = fs::last_write_time(file, ec);
  return !ec && fs::file_time_type::clock::now() - modified > std::chrono::minutes(10);
}
}  // namespace

int RemoveStaleTemporaries(const fs::path& path) {
  const std::string prefix = path.filename().string() + ".tmp-";
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  std::error_code ec;
  fs::directory_iterator it(dir, ec);
  int removed = 0;
  for (; !ec && it != fs::directory_iterator(); it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) continue;
    std::error_code type_ec;
    if (!it->is_regular_file(type_ec)) continue;
    std::error_code rm_ec;
    if (IsStale(name.substr(prefix.size()), it->path()) && fs::remove(it->path(), rm_ec)) ++removed;
  }
  return removed;
}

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

void CheckOutputFile(const fs::path& path) {
  std::error_code ec;
  const fs::path parent = path.parent_path();
  if (!parent.empty()) {
    if (!fs::exists(parent, ec)) {
      throw DataError("cannot write " + path.string() + ": folder " + parent.string() + " does not exist");
    }
    if (!fs::is_directory(parent, ec)) {
      throw DataError("cannot write " + path.string() + ": " + parent.string() + " is not a folder");
    }
  }
  if (fs::is_directory(path, ec)) throw DataError("cannot write " + path.string() + ": it is a folder");
}

void CheckWritableOutputFile(const fs::path& path) {
  CheckOutputFile(path);
  const fs::path parent = path.has_parent_path() ? path.parent_path() : ".";
  GRASPKIT_CHECK_DATA(::access(parent.c_str(), W_OK) == 0, "cannot write ", path.string(), ": the folder ",
                      parent.string(), " is not writable (", std::strerror(errno), ")");
}

void PrepareOutputFolder(const std::string& flag, const fs::path& dir) {
  std::error_code ec;
  if (fs::is_directory(dir, ec)) return;
  if (fs::exists(dir, ec)) throw DataError(flag + ": " + dir.string() + " exists and is not a folder");
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) {
    throw DataError(flag + ": cannot create the folder " + dir.string() + (ec ? ": " + ec.message() : ""));
  }
}

}  // namespace graspkit
