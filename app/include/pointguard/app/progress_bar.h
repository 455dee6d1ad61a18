#pragma once
// A one-line progress bar on stderr, drawn only when stderr is a terminal, so logs and CI
// output stay clean.
#include <chrono>
#include <cstddef>
#include <string>

namespace pointguard::app {

class ProgressBar {
 public:
  ProgressBar(std::string label, std::size_t total);
  ~ProgressBar();
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  // Sets the number of finished items; redraws at most every 100 ms.
  void Update(std::size_t done);
  // Draws 100% and ends the line; also called by the destructor.
  void Finish();

  bool enabled() const { return enabled_; }

 private:
  void Draw(std::size_t done);

  std::string label_;
  std::size_t total_;
  bool enabled_;
  bool finished_ = false;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
};

}  // namespace pointguard::app
