# Unit, property and golden tests of control/: every *_test.cpp here goes into one binary.
file(GLOB POINTGUARD_CONTROL_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
if(POINTGUARD_CONTROL_TESTS)
  pointguard_add_gtest(control_tests SOURCES ${POINTGUARD_CONTROL_TESTS} LIBS pointguard::control pointguard_test_robot_files GTest::gmock ALLOCATION_COUNTER
                       PCH <Eigen/Core> <Eigen/Geometry>)
endif()
if(TARGET control_tests AND fcl_FOUND)
  target_link_libraries(control_tests PRIVATE fcl)
  target_compile_definitions(control_tests PRIVATE POINTGUARD_HAVE_FCL=1)
endif()
