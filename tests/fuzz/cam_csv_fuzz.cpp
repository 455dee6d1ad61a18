// cam0/data.csv and cam1/data.csv (the same bytes in both, so that reading gets past the
// timestamp pairing) through EurocReader.
#include <exception>

#include "dataset_skeleton.h"
#include "pointguard/datasets/euroc_dataset.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace pointguard;
  const std::filesystem::path dir = fuzz::DatasetSkeleton();
  for (const char* camera : {"cam0", "cam1"}) fuzz::WriteFile(dir / "mav0" / camera / "data.csv", fuzz::Text(data, size));
  try {
    const datasets::EurocReader reader(dir);
    reader.CheckFrameGaps(10'000'000'000, INT64_MAX, "fuzz");
    for (const std::int64_t t_ns : reader.timestamps_ns()) (void)reader.TruthAt(t_ns);
  } catch (const std::exception&) {
  }
  return 0;
}
