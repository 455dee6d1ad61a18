// targets0/data.csv (ground truth) or, first byte odd, targets0/corners.csv, through EurocReader
// with valid cameras and targets.
#include <exception>

#include "dataset_skeleton.h"
#include "pointguard/datasets/euroc_dataset.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace pointguard;
  const std::filesystem::path dir = fuzz::DatasetSkeleton();
  const bool corners = fuzz::Choose(data, size, 2) == 1;
  const std::filesystem::path targets0 = dir / "mav0" / "targets0";
  std::filesystem::remove(targets0 / "data.csv");
  std::filesystem::remove(targets0 / "corners.csv");
  fuzz::WriteFile(targets0 / (corners ? "corners.csv" : "data.csv"), fuzz::Text(data, size));
  try {
    const datasets::EurocReader reader(dir);
    for (const auto& row : reader.ground_truth()) (void)reader.TruthAt(row.t_ns);
    for (const auto& row : reader.corner_truth()) (void)reader.CornersAt(row.t_ns);
  } catch (const std::exception&) {
  }
  return 0;
}
