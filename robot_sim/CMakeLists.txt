# robot_sim/: kinematic humanoid simulator, walking pattern, scenarios, synthetic stereo renderer, robot model files.
pointguard_add_library(robot_sim DEPENDS pointguard::control pointguard::calibration ${OpenCV_LIBS} yaml-cpp)
