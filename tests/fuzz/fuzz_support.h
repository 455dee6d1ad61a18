#pragma once
// Shared by the fuzz targets: a scratch directory per process for the readers that take a
// path, and the one rule every target checks. Bad input may throw std::exception (the
// set-up error regime: a message naming the file, field and value); anything else (a
// sanitizer report, an abort, another exception type, a hang) is a finding.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

namespace pointguard::fuzz {

// /dev/shm when there is one (no disk writes per execution), removed at exit.
inline const std::filesystem::path& ScratchDir() {
  static const std::filesystem::path dir = [] {
    const std::filesystem::path root =
        std::filesystem::is_directory("/dev/shm") ? std::filesystem::path("/dev/shm") : std::filesystem::temp_directory_path();
    std::filesystem::path path = root / ("pointguard-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(path);
    std::atexit([] {
      std::error_code ignored;
      std::filesystem::remove_all(ScratchDir(), ignored);
    });
    return path;
  }();
  return dir;
}

inline void WriteFile(const std::filesystem::path& path, std::string_view bytes) {
  std::filesystem::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

inline std::string_view Text(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

// The first byte picks one of `choices` readers; the rest is the input.
inline std::size_t Choose(const std::uint8_t*& data, std::size_t& size, std::size_t choices) {
  if (size == 0) return 0;
  const std::size_t choice = data[0] % choices;
  ++data;
  --size;
  return choice;
}

}  // namespace pointguard::fuzz
