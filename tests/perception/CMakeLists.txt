# Unit, property and golden tests of perception/: every *_test.cpp here goes into one binary.
file(GLOB POINTGUARD_PERCEPTION_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
if(POINTGUARD_PERCEPTION_TESTS)
  pointguard_add_gtest(perception_tests SOURCES ${POINTGUARD_PERCEPTION_TESTS} LIBS pointguard::perception GTest::gmock PCH <Eigen/Core> <Eigen/Geometry> <opencv2/core.hpp>)
endif()

# The `detect` command prints one JSON line per image with the tags it found.
pointguard_add_cli_test(detect_prints_json_line
  COMMAND detect ${PROJECT_SOURCE_DIR}/tests/perception/data/apriltag-upstream/34139872896_defdb2f8d9_c.jpg
  PASS_REGEX "\"detections\":\\[\\{\"center\":\\[[0-9.]+,[0-9.]+\\],\"corners\":\\[\\[")
pointguard_add_cli_test(detect_missing_image_fails
  COMMAND detect ${PROJECT_SOURCE_DIR}/tests/perception/data/no-such-image.png WILL_FAIL)
# Settings that libapriltag would overrun its buffers with (a segfault, heap corruption) are
# named with their value instead, with a non-zero exit.
pointguard_add_cli_test(detect_huge_decimate_fails
  COMMAND detect --decimate 250 ${PROJECT_SOURCE_DIR}/tests/perception/data/apriltag-upstream/34139872896_defdb2f8d9_c.jpg
  WILL_FAIL)
pointguard_add_cli_test(detect_huge_decimate_message
  COMMAND detect --decimate 250 ${PROJECT_SOURCE_DIR}/tests/perception/data/apriltag-upstream/34139872896_defdb2f8d9_c.jpg
  PASS_REGEX "quad_decimate: 250\\.0+ must be in 1\\.\\.32")
pointguard_add_cli_test(detect_huge_blur_fails
  COMMAND detect --blur 200 ${PROJECT_SOURCE_DIR}/tests/perception/data/apriltag-upstream/34139872896_defdb2f8d9_c.jpg
  WILL_FAIL)
pointguard_add_cli_test(detect_huge_blur_message
  COMMAND detect --blur 200 ${PROJECT_SOURCE_DIR}/tests/perception/data/apriltag-upstream/34139872896_defdb2f8d9_c.jpg
  PASS_REGEX "quad_sigma: 200\\.0+ must be in 0\\.\\.20")

# The range comparison of docs/perception.md: pointguard's perception next to plain libapriltag.
add_executable(perception_range_report ${CMAKE_CURRENT_SOURCE_DIR}/range_report_main.cpp)
target_link_libraries(perception_range_report PRIVATE pointguard::perception pointguard::warnings)
set_target_properties(perception_range_report PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
