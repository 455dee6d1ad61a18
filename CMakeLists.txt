cmake_minimum_required(VERSION 3.25)
# Line tables only in the default build: backtraces and profilers keep file:line, and the build
# skips the full debug information that made it twice as slow. -DCMAKE_CXX_FLAGS_RELWITHDEBINFO=...
# or CMAKE_BUILD_TYPE=Debug bring full -g back.
# (CMake appends its own "-O2 -g" to an _INIT value, so the cache entry itself is seeded.)
foreach(lang C CXX)
  if(NOT DEFINED CMAKE_${lang}_FLAGS_RELWITHDEBINFO)
    set(CMAKE_${lang}_FLAGS_RELWITHDEBINFO "-O2 -g1 -DNDEBUG" CACHE STRING "Flags of the default build: line tables only")
  endif()
endforeach()
project(pointguard VERSION 0.1.0 LANGUAGES C CXX)

# Collision-avoiding whole-body pointing for humanoids, after Sugiura et al. (ASIMO).
# One library per top-level folder; dependencies point downward only (docs/architecture.md):
#   control <- robot_sim <- app;  calibration <- datasets <- perception <- app.

option(POINTGUARD_WERROR "Treat compiler warnings as errors" OFF)
option(POINTGUARD_BUILD_TESTS "Build the tests" ON)
option(POINTGUARD_BUILD_BENCHMARKS "Build the Google Benchmark binaries (make bench turns it on)" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

# Warnings live on one interface target that every project target links privately.
add_library(pointguard_warnings INTERFACE)
add_library(pointguard::warnings ALIAS pointguard_warnings)
target_compile_options(pointguard_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast -Wcast-align
  -Wunused -Woverloaded-virtual -Wimplicit-fallthrough
  $<$<BOOL:${POINTGUARD_WERROR}>:-Werror>)

# Sanitizer builds (make asan, make tsan) instrument every target alike; fuzz builds (make fuzz)
# add libFuzzer's coverage to them and link tests/fuzz/ against libFuzzer (clang only).
set(POINTGUARD_SANITIZE "" CACHE STRING "-fsanitize= list for every target, e.g. address,undefined or thread")
option(POINTGUARD_FUZZ "Build tests/fuzz as libFuzzer binaries (clang)" OFF)
if(POINTGUARD_SANITIZE)
  add_compile_options(-fsanitize=${POINTGUARD_SANITIZE} -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${POINTGUARD_SANITIZE})
endif()
if(POINTGUARD_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d videoio)
find_package(apriltag REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(CycloneDDS REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(libdeflate REQUIRED IMPORTED_TARGET libdeflate)  # datasets/: the PNG fast path

# Precompiled headers: most translation units parse the same third-party headers (Eigen, OpenCV,
# nlohmann/json, GoogleTest), which is about half of their compile time. Each target that
# compiles more than two translation units precompiles the standard set below plus what it
# names, once. A target in one unity batch does not: building the PCH and reading its 170 MB
# back costs more than the parse it saves (perception_tests: 10 + 25 s with it, 25 s without).
# OFF builds every file from its own includes alone (the way to check that a file includes
# what it uses).
option(POINTGUARD_PCH "Precompile the common third-party headers per target" ON)
set(POINTGUARD_PCH_STD <algorithm> <array> <filesystem> <functional> <memory> <optional> <span>
    <sstream> <stdexcept> <string> <string_view> <vector>)
# pointguard_precompile_headers(TARGET <header> ...): decided at the end of the directory, once
# the target's sources and unity properties are all set.
function(pointguard_precompile_headers target)
  if(POINTGUARD_PCH)
    set(headers "")
    foreach(header IN LISTS POINTGUARD_PCH_STD ARGN)
      string(APPEND headers " [[${header}]]")
    endforeach()
    cmake_language(EVAL CODE "cmake_language(DEFER CALL pointguard_precompile_headers_now [[${target}]]${headers})")
  endif()
endfunction()
function(pointguard_precompile_headers_now target)
  pointguard_translation_units(${target} units)
  if(units GREATER 2)
    target_precompile_headers(${target} PRIVATE ${ARGN})
  endif()
endfunction()
# pointguard_translation_units(TARGET OUT): how many C++ translation units TARGET compiles, its
# unity batches counted once each.
function(pointguard_translation_units target out)
  get_target_property(sources ${target} SOURCES)
  get_target_property(unity ${target} UNITY_BUILD)
  get_target_property(batch_size ${target} UNITY_BUILD_BATCH_SIZE)
  set(batched 0)
  set(units 0)
  foreach(source IN LISTS sources)
    if(NOT source MATCHES "\\.(cc|cpp|cxx)$")
      continue()
    endif()
    get_source_file_property(alone ${source} SKIP_UNITY_BUILD_INCLUSION)
    if(unity AND NOT alone)
      math(EXPR batched "${batched} + 1")
    else()
      math(EXPR units "${units} + 1")
    endif()
  endforeach()
  if(batched GREATER 0 AND batch_size GREATER 0)
    math(EXPR units "${units} + (${batched} + ${batch_size} - 1) / ${batch_size}")
  elseif(batched GREATER 0)
    math(EXPR units "${units} + 1")
  endif()
  set(${out} ${units} PARENT_SCOPE)
endfunction()

# Unity batches: each test file and each command instantiates the same Eigen, GoogleTest,
# nlohmann/json and CLI11 templates again, which a PCH does not save (two thirds of their
# compile time is template instantiation). Compiling a target's files as one translation unit
# (batch size 0) does it once per target. Files in one batch share a TU, so their file-local
# names must differ. A smaller batch size rebuilds less after an edit and more from scratch.
# So are the libraries of calibration/, datasets/, perception/, robot_sim/ (and its model/) and
# app/; control/ compiles file by file, so that its benchmarks keep measuring the code
# generation they always did.
# OFF compiles every file on its own (the way to check that a file includes what it uses).
option(POINTGUARD_UNITY "Compile the test suites, the libraries but control/ and runtime/, and the command-line tool in unity batches" ON)
set(POINTGUARD_UNITY_BATCH_SIZE 0 CACHE STRING "source files per unity batch (0: all of a target's)")
# pointguard_unity_build(TARGET): batches TARGET's sources when POINTGUARD_UNITY is on.
function(pointguard_unity_build target)
  if(POINTGUARD_UNITY)
    set_target_properties(${target} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE ${POINTGUARD_UNITY_BATCH_SIZE})
  endif()
endfunction()

# pointguard_add_library(FOLDER DEPENDS a b ... [DEFINITIONS X=1 ...] [PCH <h> ...]): the library of one top-level folder,
# pointguard::FOLDER, from FOLDER/src/**.cpp with public headers in FOLDER/include/.
# A folder with no sources yet is an interface target, so dependents configure already.
function(pointguard_add_library folder)
  cmake_parse_arguments(ARG "" "" "DEPENDS;DEFINITIONS;PCH" ${ARGN})
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/${folder}/src/*.cpp)
  if(sources)
    add_library(pointguard_${folder} STATIC ${sources})
    set(scope PUBLIC)
    target_link_libraries(pointguard_${folder} PRIVATE pointguard::warnings)
    if(ARG_PCH)
      pointguard_precompile_headers(pointguard_${folder} ${ARG_PCH})
    endif()
  else()
    add_library(pointguard_${folder} INTERFACE)
    set(scope INTERFACE)
  endif()
  add_library(pointguard::${folder} ALIAS pointguard_${folder})
  target_include_directories(pointguard_${folder} ${scope} ${PROJECT_SOURCE_DIR}/${folder}/include)
  target_link_libraries(pointguard_${folder} ${scope} ${ARG_DEPENDS})
  if(ARG_DEFINITIONS)
    target_compile_definitions(pointguard_${folder} ${scope} ${ARG_DEFINITIONS})
  endif()
endfunction()

# Folders in dependency order, so that each sees the targets below it.
foreach(folder control calibration datasets perception robot_sim app)
  if(EXISTS ${PROJECT_SOURCE_DIR}/${folder}/CMakeLists.txt)
    add_subdirectory(${folder})
  endif()
endforeach()

if(POINTGUARD_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
