# pointguard::robot_model: robot files, URDF/SRDF import, capsule fits, the collision matrix.
# Links only the model library and its dependencies (no OpenCV, no renderer).
file(GLOB POINTGUARD_ROBOT_MODEL_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
pointguard_add_gtest(robot_model_tests SOURCES ${POINTGUARD_ROBOT_MODEL_TESTS} LIBS pointguard::robot_model ALLOCATION_COUNTER PCH <Eigen/Core> <Eigen/Geometry>)

# `pointguard model check` on TALOS and on the native humanoid, and a bad robot file (exit 1).
pointguard_add_cli_test(model_check_talos COMMAND model check --model ${PROJECT_SOURCE_DIR}/robot_sim/robots/talos/talos.yaml
  --out ${PROJECT_BINARY_DIR}/test-out/model-check-talos PASS_REGEX "segments 33, .*fits enclosing all vertices 52/52,")
pointguard_add_cli_test(model_check_native COMMAND model check --model ${PROJECT_SOURCE_DIR}/robot_sim/models/humanoid.yaml
  --out ${PROJECT_BINARY_DIR}/test-out/model-check-native PASS_REGEX "dof 18, segments 17, primitives 19, pairs 28")
pointguard_add_cli_test(model_check_missing_file_fails COMMAND model check --model /no/such/robot.yaml
  --out ${PROJECT_BINARY_DIR}/test-out/model-check-missing WILL_FAIL)
pointguard_add_cli_test(model_check_help COMMAND model check --help PASS_REGEX "--model")
