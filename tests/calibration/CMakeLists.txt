# Unit, property and golden tests of calibration/: every *_test.cpp here goes into one binary.
file(GLOB POINTGUARD_CALIBRATION_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
if(POINTGUARD_CALIBRATION_TESTS)
  pointguard_add_gtest(calibration_tests SOURCES ${POINTGUARD_CALIBRATION_TESTS} LIBS pointguard::app GTest::gmock)
endif()
