# Unit, property and golden tests of app/: every *_test.cpp here goes into one binary.
file(GLOB POINTGUARD_APP_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
if(POINTGUARD_APP_TESTS)
  pointguard_add_gtest(app_tests SOURCES ${POINTGUARD_APP_TESTS} LIBS pointguard::app GTest::gmock)
endif()
