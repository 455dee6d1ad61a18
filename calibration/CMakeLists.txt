# calibration/: stereo camera model, AprilTag family and detector wrappers, calibration boards and algorithms, calibration file I/O.
pointguard_add_library(calibration DEPENDS Eigen3::Eigen ${OpenCV_LIBS} apriltag::apriltag apriltag::apriltag-utils yaml-cpp nlohmann_json::nlohmann_json
  PCH <Eigen/Core> <Eigen/Geometry> <opencv2/core.hpp> <yaml-cpp/yaml.h> <nlohmann/json.hpp>)
pointguard_unity_build(pointguard_calibration)
