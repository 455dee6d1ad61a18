# Unit, property and golden tests of datasets/: every *_test.cpp here goes into one binary.
file(GLOB POINTGUARD_DATASETS_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
if(POINTGUARD_DATASETS_TESTS)
  pointguard_add_gtest(datasets_tests SOURCES ${POINTGUARD_DATASETS_TESTS} LIBS pointguard::app GTest::gmock)
endif()
