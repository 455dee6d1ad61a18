# Google Benchmark binaries: every <name>_bench.cpp becomes build/bin/bench/bench_<name>.
file(GLOB POINTGUARD_BENCHES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(source ${POINTGUARD_BENCHES})
  get_filename_component(stem ${source} NAME_WE)
  string(REGEX REPLACE "_bench$" "" name ${stem})
  pointguard_add_benchmark(${name} SOURCES ${source} LIBS pointguard::app)
  if(fcl_FOUND)
    target_link_libraries(bench_${name} PRIVATE fcl)
    target_compile_definitions(bench_${name} PRIVATE POINTGUARD_HAVE_FCL=1)
  endif()
endforeach()

# TALOS FK + hand Jacobians against Orocos KDL (a KDL tree built from the same URDF by urdfdom).
find_package(orocos_kdl REQUIRED)
target_link_libraries(bench_urdf_kinematics PRIVATE ${orocos_kdl_LIBRARIES})
target_include_directories(bench_urdf_kinematics PRIVATE ${orocos_kdl_INCLUDE_DIRS})
# The PNG decision: libspng and libpng beside the datasets' own decoder.
pkg_check_modules(spng REQUIRED IMPORTED_TARGET spng)
pkg_check_modules(libpng REQUIRED IMPORTED_TARGET libpng)
target_link_libraries(bench_png_decode PRIVATE PkgConfig::spng PkgConfig::libpng)
target_link_libraries(bench_plot PRIVATE PkgConfig::spng)  # its encoder beside WritePng's
