# Unit, property and golden tests of calibration/: every *_test.cpp here goes into one binary.
file(GLOB POINTGUARD_CALIBRATION_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
if(POINTGUARD_CALIBRATION_TESTS)
  pointguard_add_gtest(calibration_tests SOURCES ${POINTGUARD_CALIBRATION_TESTS} LIBS pointguard::calibration GTest::gmock PCH <Eigen/Core> <Eigen/Geometry> <opencv2/core.hpp>)
endif()

# The calibrate command's help names its options (the behaviour is tested in calibrate_cli_test.cpp).
pointguard_add_cli_test(calibrate_help COMMAND calibrate --help PASS_REGEX "--aprilgrid")
