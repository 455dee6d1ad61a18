# Unit, property and golden tests of robot_sim/: every *_test.cpp here goes into one binary.
file(GLOB POINTGUARD_ROBOT_SIM_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
if(POINTGUARD_ROBOT_SIM_TESTS)
  pointguard_add_gtest(robot_sim_tests SOURCES ${POINTGUARD_ROBOT_SIM_TESTS} LIBS pointguard::robot_sim pointguard_test_robot_files GTest::gmock ALLOCATION_COUNTER PCH <Eigen/Core> <Eigen/Geometry> <opencv2/core.hpp>)
endif()

# `pointguard scenario` from the command line: the catalogue, a bad name and a missing file
# (clear error, non-zero exit), and one fast run of a built-in scenario and of the example file.
pointguard_add_cli_test(scenario_list COMMAND scenario --list PASS_REGEX "target_inside_body.*occlusion_avoidance")
pointguard_add_cli_test(scenario_unknown_name_fails COMMAND scenario no_such_scenario --out ${PROJECT_BINARY_DIR}/test-out/scenario-unknown WILL_FAIL)
# The campaign draws its own trials: a scenario name beside --random is a mistake, not ignored.
pointguard_add_cli_test(scenario_random_with_a_name_fails COMMAND scenario arms_crossing --random 1
  --out scenario-random-with-name WILL_FAIL)
pointguard_add_cli_test(scenario_unknown_name_message COMMAND scenario no_such_scenario --out ${PROJECT_BINARY_DIR}/test-out/scenario-unknown
  PASS_REGEX "unknown scenario 'no_such_scenario' \\(known: target_inside_body")
pointguard_add_cli_test(scenario_missing_file_fails COMMAND scenario /no/such/scenario.yaml WILL_FAIL)
pointguard_add_cli_test(scenario_run_target_inside_body COMMAND scenario target_inside_body --out ${PROJECT_BINARY_DIR}/test-out/scenario-1
  PASS_REGEX "penetrations 0, nan 0, joint-limit violations 0")
pointguard_add_cli_test(scenario_run_example_file COMMAND scenario ${PROJECT_SOURCE_DIR}/robot_sim/scenarios/example.yaml
  --out ${PROJECT_BINARY_DIR}/test-out/scenario-file PASS_REGEX "scenario reach_across .*penetrations 0")
