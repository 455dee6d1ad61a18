# robot_sim/model/: pointguard::robot_model, the robot file reader (URDF + SRDF + the fields a
# URDF does not say), capsule fitting of collision geometry and the self-collision matrix.
# Light on purpose: control's users link it without OpenCV or the renderer.
find_package(urdfdom REQUIRED)
find_package(tinyxml2 REQUIRED)
find_package(assimp REQUIRED)
find_package(Qhull REQUIRED)

file(GLOB_RECURSE POINTGUARD_ROBOT_MODEL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(pointguard_robot_model STATIC ${POINTGUARD_ROBOT_MODEL_SOURCES})
add_library(pointguard::robot_model ALIAS pointguard_robot_model)
target_include_directories(pointguard_robot_model PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(pointguard_robot_model
  PUBLIC pointguard::control urdfdom::urdfdom_model
  PRIVATE pointguard::warnings yaml-cpp tinyxml2::tinyxml2 assimp::assimp Qhull::qhull_r)
pointguard_precompile_headers(pointguard_robot_model <Eigen/Core> <Eigen/Geometry> <yaml-cpp/yaml.h>)
pointguard_unity_build(pointguard_robot_model)
