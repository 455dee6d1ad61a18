#pragma once
// A fresh directory per test under the build tree, removed when the test passes (kept for
// inspection when it fails, or always with POINTGUARD_KEEP_SCRATCH set).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace pointguard::app::testing {

class ScratchDir {
 public:
  ScratchDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = std::filesystem::path(POINTGUARD_BINARY_DIR) / "test-scratch" /
            (std::string(info->test_suite_name()) + "." + info->name());
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() {
    if (!::testing::Test::HasFailure() && std::getenv("POINTGUARD_KEEP_SCRATCH") == nullptr) {
      std::filesystem::remove_all(path_);
    }
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;

  const std::filesystem::path& path() const { return path_; }
  std::string File(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

}  // namespace pointguard::app::testing
