# pointguard::robot_model: robot files, URDF/SRDF import, capsule fits, the collision matrix.
# Links only the model library and its dependencies (no OpenCV, no renderer).
file(GLOB POINTGUARD_ROBOT_MODEL_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
pointguard_add_gtest(robot_model_tests SOURCES ${POINTGUARD_ROBOT_MODEL_TESTS} LIBS pointguard::robot_model)

