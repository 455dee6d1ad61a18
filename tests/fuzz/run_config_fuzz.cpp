// `run --config FILE`: the YAML overrides of the controller, perception, DDS and sim settings.
#include <exception>
#include <string>

#include "fuzz_support.h"
#include "pointguard/app/pipeline/run_config.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  pointguard::app::RunConfig config;
  try {
    pointguard::app::ApplyRunConfigText(std::string(pointguard::fuzz::Text(data, size)), "fuzz.yaml", config);
  } catch (const std::exception&) {
  }
  return 0;
}
