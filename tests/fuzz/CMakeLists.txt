# One fuzz target per input boundary (docs/input-safety.md): <name>_fuzz.cpp defines the
# libFuzzer entry point, corpus/<name>/ holds its small committed seeds and regressions/<name>/
# every crashing input found so far (each a regression test).
#   POINTGUARD_FUZZ=ON (clang; `make asan` and `make fuzz` build it): libFuzzer binaries, and
#     ctest fuzz.<name>.smoke runs each for POINTGUARD_FUZZ_SMOKE_SECONDS on a scratch copy of
#     its corpus, after replaying its regressions.
#   otherwise (gcc, `make test`): the same entry points under replay_main.cpp; ctest
#     fuzz.<name>.replay runs every seed and regression once, then MUTANTS mutants of them (no
#     coverage guidance, no sanitizer: crashes and hangs). A count, not a time, so every machine
#     runs the same inputs; each target's count is about 3 s of it on the 2-core machine.
set(POINTGUARD_FUZZ_SMOKE_SECONDS 10 CACHE STRING "seconds of libFuzzer per target in the ctest smoke run")

# The gcc build's driver is the same for every target: compiled once, linked into each.
if(NOT POINTGUARD_FUZZ)
  add_library(pointguard_fuzz_replay_main OBJECT replay_main.cpp)
  target_link_libraries(pointguard_fuzz_replay_main PRIVATE pointguard::warnings)
endif()

# pointguard_add_fuzz(NAME MUTANTS N LIBS ...)
function(pointguard_add_fuzz name)
  cmake_parse_arguments(ARG "" "MUTANTS" "LIBS" ${ARGN})
  set(target fuzz_${name})
  if(POINTGUARD_FUZZ)
    add_executable(${target} ${name}_fuzz.cpp)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  else()
    add_executable(${target} ${name}_fuzz.cpp)
    target_link_libraries(${target} PRIVATE pointguard_fuzz_replay_main)
  endif()
  target_link_libraries(${target} PRIVATE ${ARG_LIBS} pointguard::warnings)
  target_compile_definitions(${target} PRIVATE POINTGUARD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  set_target_properties(${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin/fuzz)
  set(corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
  set(regressions ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
  set(replayed ${corpus})
  if(EXISTS ${regressions})
    list(APPEND replayed ${regressions})
  endif()
  if(POINTGUARD_FUZZ)
    set(scratch ${PROJECT_BINARY_DIR}/fuzz-corpus/${name})
    add_test(NAME fuzz.${name}.smoke
             COMMAND ${CMAKE_COMMAND} -E env CYCLONEDDS_URI=${POINTGUARD_DDS_LOOPBACK_URI}
                     ${CMAKE_CURRENT_SOURCE_DIR}/smoke.sh $<TARGET_FILE:${target}> ${corpus} ${regressions} ${scratch}
                     ${POINTGUARD_FUZZ_SMOKE_SECONDS})
    set_tests_properties(fuzz.${name}.smoke PROPERTIES LABELS fuzz TIMEOUT 300)
  elseif(EXISTS ${corpus})  # the DDS seeds come from fuzz_write_dds_seeds (below)
    add_test(NAME fuzz.${name}.replay COMMAND ${target} --mutants ${ARG_MUTANTS} ${replayed})
    set_tests_properties(fuzz.${name}.replay PROPERTIES LABELS fuzz TIMEOUT 300 ENVIRONMENT "${POINTGUARD_TEST_ENV}")
  endif()
endfunction()

pointguard_add_fuzz(png_decode MUTANTS 1000000 LIBS pointguard::datasets)
pointguard_add_fuzz(cam_csv MUTANTS 15000 LIBS pointguard::datasets)
pointguard_add_fuzz(targets_yaml MUTANTS 100000 LIBS pointguard::datasets)
pointguard_add_fuzz(truth_csv MUTANTS 12000 LIBS pointguard::datasets)
pointguard_add_fuzz(calibration_yaml MUTANTS 40000 LIBS pointguard::calibration)
pointguard_add_fuzz(run_config MUTANTS 150000 LIBS pointguard::app)
pointguard_add_fuzz(scenario MUTANTS 50000 LIBS pointguard::robot_sim)
pointguard_add_fuzz(robot_model MUTANTS 3000 LIBS pointguard::robot_sim)
pointguard_add_fuzz(robot_file MUTANTS 25000 LIBS pointguard::robot_model)
pointguard_add_fuzz(srdf MUTANTS 120000 LIBS pointguard::robot_model)
pointguard_add_fuzz(mesh MUTANTS 1500 LIBS pointguard::robot_model)
pointguard_add_fuzz(urdf_import MUTANTS 2500 LIBS pointguard::robot_model)
pointguard_add_fuzz(dds_targets MUTANTS 400000 LIBS pointguard::app)
pointguard_add_fuzz(dds_command MUTANTS 350000 LIBS pointguard::app)
pointguard_add_fuzz(dds_joint_state MUTANTS 350000 LIBS pointguard::app)

# The DDS targets' seeds are written by this program (run once by hand; the seeds are committed).
if(NOT POINTGUARD_FUZZ)
  add_executable(fuzz_write_dds_seeds write_dds_seeds.cpp)
  target_link_libraries(fuzz_write_dds_seeds PRIVATE pointguard::app)
  set_target_properties(fuzz_write_dds_seeds PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin/fuzz)
endif()
