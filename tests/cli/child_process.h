#pragma once
// A program started without a shell, its stderr on a pipe (stdout to /dev/null), for the tests
// that signal a running command or read its stderr while it runs (train under Ctrl-C, serve).
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <functional>
#include <string>
#include <vector>

namespace graspkit::test {

class ChildProcess {
 public:
  // Starts `exe args...`; pid() stays -1 when the pipe cannot be made.
  ChildProcess(const std::string& exe, const std::vector<std::string>& args) {
    int fds[2];
    if (::pipe(fds) != 0) return;
    pid_ = ::fork();
    if (pid_ == 0) {
      ::dup2(fds[1], 2);
      const int null = ::open("/dev/null", O_WRONLY);
      ::dup2(null, 1);
      ::close(fds[0]);
      ::close(fds[1]);
      std::vector<char*> argv{const_cast<char*>(exe.c_str())};
      for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
      argv.push_back(nullptr);
      ::execv(exe.c_str(), argv.data());
      ::_exit(127);
    }
    ::close(fds[1]);
    err_fd_ = fds[0];
  }
  ~ChildProcess() {
    if (pid_ > 0 && !reaped_) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
    if (err_fd_ >= 0) ::close(err_fd_);
  }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  pid_t pid() const { return pid_; }
  const std::string& err() const { return err_; }
  void Signal(int sig) {
    if (pid_ > 0) ::kill(pid_, sig);  // never kill(-1, sig)
  }

  // Reads stderr until `done(err())` holds (true) or stderr ends / `timeout_s` passes (false).
  bool WaitForStderr(const std::function<bool(const std::string&)>& done, double timeout_s) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (!done(err_)) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
      if (left.count() <= 0 || !ReadSome(static_cast<int>(left.count()))) return false;
    }
    return true;
  }
  // Reads stderr until it contains `needle`.
  bool WaitForStderr(const std::string& needle, double timeout_s) {
    return WaitForStderr([&needle](const std::string& err) { return err.find(needle) != std::string::npos; },
                         timeout_s);
  }

  // Reads stderr to its end and waits for the exit. @return the wait status.
  int Wait() {
    while (ReadSome(120000)) {
    }
    int status = 0;
    ::waitpid(pid_, &status, 0);
    reaped_ = true;
    return status;
  }

 private:
  // Whether some bytes came within the time (false too at the end of stderr).
  bool ReadSome(int timeout_ms) {
    pollfd p{err_fd_, POLLIN, 0};
    if (::poll(&p, 1, timeout_ms) <= 0) return false;
    char buf[4096];
    const ssize_t n = ::read(err_fd_, buf, sizeof buf);
    if (n <= 0) return false;
    err_.append(buf, static_cast<size_t>(n));
    return true;
  }

  pid_t pid_ = -1;
  int err_fd_ = -1;
  bool reaped_ = false;
  std::string err_;
};

}  // namespace graspkit::test
