# Unit, property and golden tests of robot_sim/: every *_test.cpp here goes into one binary.
file(GLOB POINTGUARD_ROBOT_SIM_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
if(POINTGUARD_ROBOT_SIM_TESTS)
  pointguard_add_gtest(robot_sim_tests SOURCES ${POINTGUARD_ROBOT_SIM_TESTS} LIBS pointguard::app GTest::gmock)
endif()
