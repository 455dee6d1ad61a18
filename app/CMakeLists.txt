# app/: the `pointguard` CLI (DDS bridge, recorder, pipeline, plots and videos). pointguard::app
# is the library; the binary adds one file per subcommand.

# app/runtime/: pointguard::runtime, the infrastructure under the app (clocks, periodic loop and
# thread, lock-free SPSC queue, lockstep scheduler, stop signal). It depends on nothing of
# pointguard, so its tests and benchmarks link it alone.
file(GLOB POINTGUARD_RUNTIME_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/runtime/src/*.cpp)
add_library(pointguard_runtime STATIC ${POINTGUARD_RUNTIME_SOURCES})
add_library(pointguard::runtime ALIAS pointguard_runtime)
target_include_directories(pointguard_runtime PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/runtime/include)
target_link_libraries(pointguard_runtime PUBLIC Threads::Threads PRIVATE pointguard::warnings)

file(GLOB_RECURSE POINTGUARD_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(pointguard_app STATIC ${POINTGUARD_APP_SOURCES})
add_library(pointguard::app ALIAS pointguard_app)
target_include_directories(pointguard_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(pointguard_app
  PUBLIC pointguard::runtime CLI11::CLI11 nlohmann_json::nlohmann_json Threads::Threads
  PRIVATE pointguard::warnings)
pointguard_precompile_headers(pointguard_app <Eigen/Core> <Eigen/Geometry> <opencv2/core.hpp> <nlohmann/json.hpp>)
pointguard_unity_build(pointguard_app)
# The DDS bridge compiles file by file: Cyclone's and the IDL-generated C headers do not share a
# translation unit with OpenCV's (redefinitions in imgproc.hpp), and its files share helper names.
file(GLOB POINTGUARD_APP_DDS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/dds/*.cpp)
set_source_files_properties(${POINTGUARD_APP_DDS_SOURCES} PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
foreach(lib control calibration datasets perception robot_sim robot_model)
  if(TARGET pointguard::${lib})
    target_link_libraries(pointguard_app PUBLIC pointguard::${lib})
  endif()
endforeach()

# DDS: IDL generation and the Cyclone DDS bridge (app/dds/dds.cmake adds to pointguard_app).
include(${CMAKE_CURRENT_SOURCE_DIR}/dds/dds.cmake OPTIONAL)
# The run viewer's page: three.js bundled at build time (app/view/view.cmake adds to pointguard_app).
include(${CMAKE_CURRENT_SOURCE_DIR}/view/view.cmake)

# Each file in commands/ registers one subcommand from a static initialiser, so they are
# compiled into the executable itself (a static library would drop them at link time).
file(GLOB POINTGUARD_COMMAND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/commands/*.cpp)
add_executable(pointguard main.cpp ${POINTGUARD_COMMAND_SOURCES})
target_compile_definitions(pointguard PRIVATE
  POINTGUARD_VERSION="${PROJECT_VERSION}"
  POINTGUARD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(pointguard PRIVATE pointguard::app pointguard::warnings)
pointguard_precompile_headers(pointguard <Eigen/Core> <Eigen/Geometry> <opencv2/core.hpp> <nlohmann/json.hpp> <CLI/CLI.hpp>)
pointguard_unity_build(pointguard)
