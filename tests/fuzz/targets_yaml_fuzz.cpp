// targets0/sensor.yaml (tag family, size, targets and their hands).
#include <exception>

#include "fuzz_support.h"
#include "pointguard/datasets/euroc_dataset.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path path = pointguard::fuzz::ScratchDir() / "targets.yaml";
  pointguard::fuzz::WriteFile(path, pointguard::fuzz::Text(data, size));
  try {
    const pointguard::datasets::TargetsDescription targets = pointguard::datasets::ReadTargetsYaml(path);
    for (const auto& target : targets.targets) (void)targets.Find(target.id);
  } catch (const std::exception&) {
  }
  return 0;
}
