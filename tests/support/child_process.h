#pragma once
// build/bin/pointguard as a child process, for the tests that stop a command with SIGINT and
// check what it leaves behind. Header-only; POINTGUARD_BINARY_DIR comes from the test target.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

namespace pointguard::testing {

inline std::string PointguardBinary() { return std::string(POINTGUARD_BINARY_DIR) + "/bin/pointguard"; }

// Starts `pointguard args...` with stdout (and, with quiet_stderr, stderr) on /dev/null.
// Returns the child's pid, or -1 when fork failed.
inline pid_t SpawnPointguard(const std::vector<std::string>& args, bool quiet_stderr) {
  const std::string binary = PointguardBinary();
  std::vector<char*> argv;  // built before fork: the child only execs
  argv.push_back(const_cast<char*>(binary.c_str()));
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const pid_t child = fork();
  if (child == 0) {
    const int devnull = ::open("/dev/null", O_WRONLY);
    dup2(devnull, STDOUT_FILENO);
    if (quiet_stderr) dup2(devnull, STDERR_FILENO);
    execv(binary.c_str(), argv.data());
    _exit(127);
  }
  return child;
}

// Polls every `poll` until `file` exists and holds more than `bytes`, for at most `timeout`.
inline void WaitForFileLargerThan(const std::filesystem::path& file, std::uintmax_t bytes,
                                  std::chrono::seconds timeout, std::chrono::milliseconds poll) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline &&
         !(std::filesystem::exists(file) && std::filesystem::file_size(file) > bytes)) {
    std::this_thread::sleep_for(poll);
  }
}

// Sends SIGINT to `child` and waits for it; false when waitpid fails.
inline bool InterruptAndWait(pid_t child, int& status) {
  kill(child, SIGINT);
  status = 0;
  return waitpid(child, &status, 0) == child;
}

}  // namespace pointguard::testing
