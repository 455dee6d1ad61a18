# Test suites mirror the source tree: tests/<folder>/ tests <folder>/ and links only that
# folder's library (and what it depends on), so a test that reaches up a layer does not build.
find_package(GTest REQUIRED)
find_package(fcl QUIET)  # differential tests and benchmarks against FCL
include(GoogleTest)

# Every test and benchmark talks DDS over loopback only, whatever the caller's environment.
set(POINTGUARD_DDS_LOOPBACK_URI "file://${PROJECT_SOURCE_DIR}/app/dds/cyclonedds-loopback.xml")
set(POINTGUARD_TEST_ENV
  "CYCLONEDDS_URI=${POINTGUARD_DDS_LOOPBACK_URI}"
  "POINTGUARD_SOURCE_DIR=${PROJECT_SOURCE_DIR}")

# pointguard_add_gtest(NAME SOURCES a.cpp b.cpp LIBS pointguard::control [LABELS x] [ALLOCATION_COUNTER]
#                     [PCH <header> ...])
# One ctest entry per TEST(); binaries land in build/bin/tests. ALLOCATION_COUNTER compiles in
# support/allocation_counter.cpp (it interposes malloc for the whole binary). GoogleTest is
# precompiled with the standard set, and the PCH headers (e.g. <Eigen/Core>) with them, when the
# suite compiles more than two translation units.
function(pointguard_add_gtest name)
  cmake_parse_arguments(ARG "ALLOCATION_COUNTER" "" "SOURCES;LIBS;LABELS;PCH" ${ARGN})
  if(ARG_ALLOCATION_COUNTER)
    list(APPEND ARG_SOURCES ${PROJECT_SOURCE_DIR}/tests/support/allocation_counter.cpp)
    # It replaces the global operator new: on its own, not batched with a test's code.
    set_source_files_properties(${PROJECT_SOURCE_DIR}/tests/support/allocation_counter.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
  endif()
  add_executable(${name} ${ARG_SOURCES})
  pointguard_unity_build(${name})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main pointguard::warnings)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)  # "support/scratch_dir.h"
  list(LENGTH ARG_SOURCES n_sources)
  pointguard_precompile_headers(${name} <gtest/gtest.h> ${ARG_PCH})
  if(n_sources GREATER 2)
    # Through a PCH, GCC 12 reports its known false positives in std::string's inlined copies
    # (`std::string(dir) + "/file"` at -O2) as if they were the test's code. The libraries keep
    # both warnings; ASan checks the tests' bounds at run time (make asan).
    if(POINTGUARD_PCH AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
      target_compile_options(${name} PRIVATE -Wno-array-bounds -Wno-stringop-overflow -Wno-stringop-overread)
    endif()
  endif()
  target_compile_definitions(${name} PRIVATE
    POINTGUARD_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    POINTGUARD_BINARY_DIR="${PROJECT_BINARY_DIR}")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin/tests)
  gtest_discover_tests(${name}
    TEST_PREFIX "${name}."
    DISCOVERY_TIMEOUT 120
    # gtest_discover_tests splits list-valued properties, so each property holds one value.
    PROPERTIES ENVIRONMENT "CYCLONEDDS_URI=${POINTGUARD_DDS_LOOPBACK_URI}"
               ENVIRONMENT_MODIFICATION "POINTGUARD_SOURCE_DIR=set:${PROJECT_SOURCE_DIR}"
               LABELS "${ARG_LABELS}")
endfunction()

# The repository's robot model files for the suites below robot_sim (support/robot_files.h).
# robot_sim's loader is linked privately: a control test sees control's headers only.
add_library(pointguard_test_robot_files STATIC ${CMAKE_CURRENT_SOURCE_DIR}/support/robot_files.cpp)
target_include_directories(pointguard_test_robot_files PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pointguard_test_robot_files PUBLIC pointguard::control PRIVATE pointguard::robot_sim pointguard::warnings)
target_compile_definitions(pointguard_test_robot_files PRIVATE POINTGUARD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# pointguard_add_benchmark(NAME SOURCES a.cpp LIBS ...): build/bin/bench/bench_NAME, run by `make bench`.
function(pointguard_add_benchmark name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(bench_${name} ${ARG_SOURCES})
  target_link_libraries(bench_${name} PRIVATE ${ARG_LIBS} benchmark::benchmark pointguard::warnings)
  target_compile_definitions(bench_${name} PRIVATE
    POINTGUARD_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    POINTGUARD_BINARY_DIR="${PROJECT_BINARY_DIR}")
  set_target_properties(bench_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin/bench)
endfunction()

# pointguard_add_cli_test(NAME COMMAND args... [WILL_FAIL] [PASS_REGEX re]): runs build/bin/pointguard.
function(pointguard_add_cli_test name)
  cmake_parse_arguments(ARG "WILL_FAIL" "PASS_REGEX;FAIL_REGEX" "COMMAND" ${ARGN})
  add_test(NAME cli.${name} COMMAND $<TARGET_FILE:pointguard> ${ARG_COMMAND}
           WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
  set_tests_properties(cli.${name} PROPERTIES ENVIRONMENT "${POINTGUARD_TEST_ENV}")
  if(ARG_WILL_FAIL)
    set_tests_properties(cli.${name} PROPERTIES WILL_FAIL TRUE)
  endif()
  if(ARG_PASS_REGEX)
    set_tests_properties(cli.${name} PROPERTIES PASS_REGULAR_EXPRESSION "${ARG_PASS_REGEX}")
  endif()
  if(ARG_FAIL_REGEX)
    set_tests_properties(cli.${name} PROPERTIES FAIL_REGULAR_EXPRESSION "${ARG_FAIL_REGEX}")
  endif()
endfunction()

set(POINTGUARD_TEST_FOLDERS control calibration datasets perception robot_sim robot_model runtime app regression tools fuzz)
if(POINTGUARD_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  list(APPEND POINTGUARD_TEST_FOLDERS bench)
endif()
foreach(folder ${POINTGUARD_TEST_FOLDERS})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/CMakeLists.txt)
    add_subdirectory(${folder})
  endif()
endforeach()
