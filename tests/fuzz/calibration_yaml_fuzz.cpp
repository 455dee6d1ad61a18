// The calibration files pointguard reads: the first byte picks cam?/sensor.yaml (EuRoC),
// camera_info.yaml (ROS), an AprilTag grid board file, or a stereo pair (this input as
// cam1/sensor.yaml beside a valid cam0) as `calibrate` writes them and `run --camera`,
// `control-node --calibration` read them.
#include <exception>

#include "dataset_skeleton.h"
#include "pointguard/calibration/board.h"
#include "pointguard/calibration/camera_info.h"
#include "pointguard/calibration/sensor_yaml.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace pointguard;
  const std::size_t which = fuzz::Choose(data, size, 4);
  const std::filesystem::path path = fuzz::ScratchDir() / "calibration.yaml";
  fuzz::WriteFile(path, fuzz::Text(data, size));
  try {
    switch (which) {
      case 0: (void)calibration::ReadSensorYaml(path); break;
      case 1: {
        const calibration::CameraInfo info = calibration::ReadCameraInfoYaml(path);
        (void)calibration::ToCameraModel(info, path.string());
        break;
      }
      case 2: (void)calibration::CalibrationBoard::ReadYaml(path); break;
      default: (void)calibration::ReadStereoRig(fuzz::DatasetSkeleton() / "mav0" / "cam0" / "sensor.yaml", path); break;
    }
  } catch (const std::exception&) {
  }
  return 0;
}
