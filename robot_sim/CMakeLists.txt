# robot_sim/: kinematic humanoid simulator, walking pattern, scenarios, synthetic stereo renderer, robot model files.
# datasets: the renderer reports what each camera sees of a tag in the dataset's own terms
# (datasets::Visibility), the truth `generate` writes.
# robot_model: LoadRobotModel takes a robot file (URDF + SRDF) wherever it takes the native YAML.
pointguard_add_library(robot_sim DEPENDS pointguard::control pointguard::robot_model pointguard::calibration pointguard::datasets ${OpenCV_LIBS} yaml-cpp
  PCH <Eigen/Core> <Eigen/Geometry> <opencv2/core.hpp> <yaml-cpp/yaml.h>)
# robot_sim/model/: pointguard::robot_model (robot files, URDF/SRDF import, capsule fitting), no OpenCV.
add_subdirectory(model)
