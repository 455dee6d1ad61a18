// Without libFuzzer (gcc builds): runs the fuzz entry point once on every file named on the
// command line or inside the directories named, so `make test` replays the seed corpora and
// every crash regression. With --mutants N it then runs N mutants of those inputs (bit flips,
// random bytes, insertions, erasures, copies, truncations; random seed 1), the same N on every
// machine, so a failure repeats; --mutate-seconds S stops after S seconds instead, or first.
// This is `make test`'s fuzz smoke: no coverage guidance and no sanitizer, so it finds crashes,
// aborts and hangs only.
#include <algorithm>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);
extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv) __attribute__((weak));

namespace {

using Bytes = std::vector<std::uint8_t>;

// One to four edits of `input`, as libFuzzer's simplest mutators make them.
Bytes Mutate(const Bytes& input, std::mt19937_64& random) {
  Bytes out = input;
  const auto below = [&random](std::size_t n) { return n == 0 ? 0 : static_cast<std::size_t>(random() % n); };
  for (std::size_t edits = 1 + below(4); edits > 0; --edits) {
    switch (below(6)) {
      case 0:
        if (!out.empty()) out[below(out.size())] ^= static_cast<std::uint8_t>(1u << below(8));
        break;
      case 1:
        if (!out.empty()) out[below(out.size())] = static_cast<std::uint8_t>(random());
        break;
      case 2:
        out.insert(out.begin() + static_cast<std::ptrdiff_t>(below(out.size() + 1)), static_cast<std::uint8_t>(random()));
        break;
      case 3:
        if (!out.empty()) {
          const std::size_t at = below(out.size());
          out.erase(out.begin() + static_cast<std::ptrdiff_t>(at),
                    out.begin() + static_cast<std::ptrdiff_t>(at + 1 + below(std::min<std::size_t>(16, out.size() - at))));
        }
        break;
      case 4:
        if (!out.empty() && out.size() < (1u << 16)) {
          const std::size_t from = below(out.size()), n = 1 + below(std::min<std::size_t>(64, out.size() - from));
          const Bytes piece(out.begin() + static_cast<std::ptrdiff_t>(from), out.begin() + static_cast<std::ptrdiff_t>(from + n));
          out.insert(out.begin() + static_cast<std::ptrdiff_t>(below(out.size() + 1)), piece.begin(), piece.end());
        }
        break;
      default:
        out.resize(below(out.size() + 1));
        break;
    }
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (LLVMFuzzerInitialize) LLVMFuzzerInitialize(&argc, &argv);
  double mutate_seconds = std::numeric_limits<double>::infinity();
  long mutants_wanted = -1;  // unbounded unless --mutants
  bool mutate = false;
  std::vector<std::filesystem::path> files;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if (flag == "--mutate-seconds" && i + 1 < argc) {
      mutate_seconds = std::stod(argv[++i]);
      mutate = true;
      continue;
    }
    if (flag == "--mutants" && i + 1 < argc) {
      mutants_wanted = std::stol(argv[++i]);
      mutate = true;
      continue;
    }
    const std::filesystem::path arg = argv[i];
    if (std::filesystem::is_directory(arg)) {
      for (const auto& entry : std::filesystem::directory_iterator(arg)) {
        if (entry.is_regular_file()) files.push_back(entry.path());
      }
    } else if (std::filesystem::is_regular_file(arg)) {
      files.push_back(arg);
    } else {
      std::fprintf(stderr, "%s: no such file or directory\n", argv[i]);
      return 1;
    }
  }
  std::sort(files.begin(), files.end());
  std::vector<Bytes> inputs;
  for (const std::filesystem::path& file : files) {
    std::ifstream in(file, std::ios::binary);
    inputs.emplace_back((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    LLVMFuzzerTestOneInput(inputs.back().data(), inputs.back().size());
  }
  std::printf("replayed %zu inputs\n", files.size());
  if (files.empty()) return 1;
  if (mutate) {
    std::mt19937_64 random(1);
    const auto start = std::chrono::steady_clock::now();
    long mutants = 0;
    while ((mutants_wanted < 0 || mutants < mutants_wanted) &&
           std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() < mutate_seconds) {
      const Bytes mutant = Mutate(inputs[static_cast<std::size_t>(random() % inputs.size())], random);
      const auto before = std::chrono::steady_clock::now();
      LLVMFuzzerTestOneInput(mutant.data(), mutant.size());
      const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - before).count();
      if (took > 1.0) {  // a slow input is a finding too: keep it to look at
        const std::string name = "slow-mutant-" + std::to_string(mutants);
        std::ofstream(name, std::ios::binary).write(reinterpret_cast<const char*>(mutant.data()), static_cast<std::streamsize>(mutant.size()));
        std::printf("mutant %ld took %.1f s: written to %s\n", mutants, took, name.c_str());
      }
      ++mutants;
    }
    std::printf("ran %ld mutants in %.1f s (random seed 1)\n", mutants,
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  return 0;
}
