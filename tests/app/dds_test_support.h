#pragma once
// Helpers for the DDS tests: a domain of their own, and bounded waits.
//
// ctest runs tests in parallel, and other builds on this machine may run theirs: every
// test process claims a free domain id (an flock on /tmp/pointguard-dds-domain-<id>.lock,
// held until the process exits) so that no two tests ever see each other's samples. All
// of them run on the shipped loopback configuration.
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <thread>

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

}  // namespace pointguard::app::dds::testing
