#pragma once
// A valid little ASL/EuRoC dataset in the fuzz scratch directory; each target overwrites the
// one file it fuzzes and opens the dataset.
#include <string>

#include "fuzz_support.h"

namespace pointguard::fuzz {

inline constexpr const char* kSensorYaml =
    "sensor_type: camera\n"
    "T_BS:\n  cols: 4\n  rows: 4\n  data: [1, 0, 0, %X%, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1]\n"
    "rate_hz: 10\nresolution: [64, 48]\ncamera_model: pinhole\nintrinsics: [50, 50, 31.5, 23.5]\n"
    "distortion_model: radial-tangential\ndistortion_coefficients: [-0.1, 0.01, 0.001, -0.0005]\n";

inline constexpr const char* kCameraCsv =
    "#timestamp [ns],filename\n1000000000,1000000000.png\n1100000000,1100000000.png\n1200000000,1200000000.png\n";

inline constexpr const char* kTargetsYaml =
    "tag_family: tag36h11\ntag_size: 0.08\ntargets:\n  - {id: 3, hand: right}\n  - {id: 7, hand: left}\n";

// DIR/mav0 with both cameras (3 frames, empty image files) and targets0/sensor.yaml.
inline std::filesystem::path DatasetSkeleton() {
  static const std::filesystem::path dir = [] {
    const std::filesystem::path root = ScratchDir() / "dataset";
    for (const char* camera : {"cam0", "cam1"}) {
      std::string yaml = kSensorYaml;
      yaml.replace(yaml.find("%X%"), 3, camera[3] == '0' ? "0" : "0.065");
      WriteFile(root / "mav0" / camera / "sensor.yaml", yaml);
      WriteFile(root / "mav0" / camera / "data.csv", kCameraCsv);
      for (const char* t : {"1000000000", "1100000000", "1200000000", "0", "1", "2"}) {
        WriteFile(root / "mav0" / camera / "data" / (std::string(t) + ".png"), "");
      }
    }
    WriteFile(root / "mav0" / "targets0" / "sensor.yaml", kTargetsYaml);
    return root;
  }();
  return dir;
}

}  // namespace pointguard::fuzz
