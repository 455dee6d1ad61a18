# robot_sim/: kinematic humanoid simulator, walking pattern, scenarios, synthetic stereo renderer, robot model files.
# datasets: the renderer reports what each camera sees of a tag in the dataset's own terms
# (datasets::Visibility), the truth `generate` writes.
# robot_model: LoadRobotModel takes a robot file (URDF + SRDF) wherever it takes the native YAML.
pointguard_add_library(robot_sim DEPENDS pointguard::control pointguard::robot_model pointguard::calibration pointguard::datasets ${OpenCV_LIBS} yaml-cpp
  PCH <Eigen/Core> <Eigen/Geometry> <opencv2/core.hpp> <yaml-cpp/yaml.h>)
pointguard_unity_build(pointguard_robot_sim)
# Two files compile on their own. The renderer's Impl holds file-local types, which GCC reports
# (-Wsubobject-linkage) once the file is included into a batch as if it were a header. The
# reach benchmark's file-local kInf and Contains are also names in control_loop.cpp and
# stereo_renderer.cpp.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/stereo_renderer.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/reach_benchmark.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
# robot_sim/model/: pointguard::robot_model (robot files, URDF/SRDF import, capsule fitting), no OpenCV.
add_subdirectory(model)
