# robot_sim/: kinematic humanoid simulator, walking pattern, scenarios, synthetic stereo renderer, robot model files.
pointguard_add_library(robot_sim DEPENDS pointguard::control pointguard::calibration ${OpenCV_LIBS} yaml-cpp)
# robot_sim/model/: pointguard::robot_model (robot files, URDF/SRDF import, capsule fitting), no OpenCV.
add_subdirectory(model)
