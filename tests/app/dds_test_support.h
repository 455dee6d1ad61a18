#pragma once
// Helpers for the DDS tests: a domain of their own, bounded waits, and child processes.
//
// ctest runs tests in parallel, and other builds on this machine may run theirs: every
// test process claims a free domain id (an flock on /tmp/pointguard-dds-domain-<id>.lock,
// held until the process exits) so that no two tests ever see each other's samples. All
// of them run on the shipped loopback configuration.
#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "pointguard/app/dds/domain.h"

namespace pointguard::app::dds::testing {

// A domain id in [1, 200] that no other live process has claimed through this function.
inline std::uint32_t ClaimTestDomainId() {
  static const std::uint32_t claimed = [] {
    const auto start = static_cast<std::uint32_t>(getpid());
    for (std::uint32_t k = 0; k < 200; ++k) {
      const std::uint32_t id = 1 + (start + k) % 200;
      const std::string path = "/tmp/pointguard-dds-domain-" + std::to_string(id) + ".lock";
      const int fd = open(path.c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0666);
      if (fd < 0) continue;
      if (flock(fd, LOCK_EX | LOCK_NB) == 0) return id;  // fd stays open: the lock lives on
      close(fd);
    }
    throw std::runtime_error("no free DDS test domain id in [1, 200]");
  }();
  return claimed;
}

// The configuration every test uses: what a binary resolves with CYCLONEDDS_URI unset.
inline DomainConfig LoopbackConfig() { return ResolveDomainConfig("", nullptr); }

// Polls `done` every millisecond for at most `timeout`; true once it holds.
inline bool WaitFor(const std::function<bool()>& done,
                    std::chrono::milliseconds timeout = std::chrono::milliseconds(5000)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return true;
}

// The built `pointguard` binary, the shipped loopback configuration and the humanoid model.
inline std::string PointguardBinary() { return std::string(POINTGUARD_BINARY_DIR) + "/bin/pointguard"; }
inline std::string LoopbackXmlPath() {
  return std::string(POINTGUARD_SOURCE_DIR) + "/app/dds/cyclonedds-loopback.xml";
}
inline std::string HumanoidModelPath() {
  return std::string(POINTGUARD_SOURCE_DIR) + "/robot_sim/models/humanoid.yaml";
}

// A child process started by the test, with its stdout on a pipe. It is ended only by its
// own PID: SIGKILL on Kill() or destruction, unless it has exited and been reaped.
class Child {
 public:
  // `environment`: extra NAME=VALUE entries for the child.
  explicit Child(std::vector<std::string> argv, std::vector<std::string> environment = {}) {
    int fds[2];
    if (pipe2(fds, O_CLOEXEC) != 0) throw std::runtime_error("pipe2 failed");
    pid_ = fork();
    if (pid_ < 0) throw std::runtime_error("fork failed");
    if (pid_ == 0) {
      dup2(fds[1], STDOUT_FILENO);
      for (auto& entry : environment) putenv(entry.data());
      std::vector<char*> args;
      for (auto& arg : argv) args.push_back(arg.data());
      args.push_back(nullptr);
      execv(args[0], args.data());
      _exit(127);
    }
    close(fds[1]);
    out_ = fds[0];
    fcntl(out_, F_SETFL, O_NONBLOCK);
  }
  ~Child() {
    Kill();
    close(out_);
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  pid_t pid() const { return pid_; }
  // SIGKILL by PID and reap; nothing when it already exited.
  void Kill() {
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
      pid_ = -1;
    }
  }
  // SIGTERM by PID: a pointguard node stops cleanly and prints its report.
  void Stop() {
    if (pid_ > 0) kill(pid_, SIGTERM);
  }
  // Reads stdout to EOF and reaps, for at most `timeout`; the exit code (128 + signal when
  // killed), or -1 on timeout.
  int Finish(std::chrono::seconds timeout, std::string* output) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    char buffer[4096];
    for (;;) {
      const ssize_t n = read(out_, buffer, sizeof buffer);
      if (n > 0) output->append(buffer, static_cast<std::size_t>(n));
      int status = 0;
      if (n == 0 && pid_ > 0 && waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      }
      if (std::chrono::steady_clock::now() >= deadline) return -1;
      if (n <= 0) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }

 private:
  pid_t pid_ = -1;
  int out_ = -1;
};

}  // namespace pointguard::app::dds::testing
