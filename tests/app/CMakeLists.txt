# Unit, property and golden tests of app/: every *_test.cpp here goes into one binary.
file(GLOB POINTGUARD_APP_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
if(POINTGUARD_APP_TESTS)
  pointguard_add_gtest(app_tests SOURCES ${POINTGUARD_APP_TESTS} LIBS pointguard::app GTest::gmock)
endif()

# DDS: the monitor subscribes on loopback for a bounded time and prints its final report.
pointguard_add_cli_test(dds_monitor_bounded COMMAND monitor --duration 0.5 --interval 0.25 --domain 231
  PASS_REGEX "total rt/joint_states +samples=0")
