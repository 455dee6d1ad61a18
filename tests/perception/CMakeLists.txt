# Unit, property and golden tests of perception/: every *_test.cpp here goes into one binary.
file(GLOB POINTGUARD_PERCEPTION_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
if(POINTGUARD_PERCEPTION_TESTS)
  pointguard_add_gtest(perception_tests SOURCES ${POINTGUARD_PERCEPTION_TESTS} LIBS pointguard::app GTest::gmock)
endif()
