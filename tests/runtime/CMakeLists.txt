# Tests of app/runtime/ (pointguard::runtime): clocks, the periodic loop and thread, the SPSC
# queue, the lockstep scheduler and the stop signal. Every *_test.cpp here goes into one binary.
file(GLOB POINTGUARD_RUNTIME_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
if(POINTGUARD_RUNTIME_TESTS)
  pointguard_add_gtest(runtime_tests SOURCES ${POINTGUARD_RUNTIME_TESTS} LIBS pointguard::runtime ALLOCATION_COUNTER)
endif()
