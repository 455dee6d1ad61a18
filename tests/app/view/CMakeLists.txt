# The viewer (app/src/view, the visualisation topics in app/src/dds, app/view): DDS read-back,
# the URDF in urdfdom, and view.html in headless Chromium.
pkg_check_modules(urdfdom REQUIRED IMPORTED_TARGET urdfdom)
file(GLOB POINTGUARD_VIEW_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
pointguard_add_gtest(view_tests SOURCES ${POINTGUARD_VIEW_TESTS} ALLOCATION_COUNTER
  LIBS pointguard::app pointguard_test_robot_files PkgConfig::urdfdom PCH <Eigen/Core> <Eigen/Geometry> <opencv2/core.hpp> <nlohmann/json.hpp>)

# view.html of runs, opened by Debian's Chromium (tools/debian-packages.txt). Each run, its page
# and the browser check are ctest fixtures, so a page is written before a browser opens it.
find_program(POINTGUARD_CHROMIUM NAMES chromium chromium-browser REQUIRED)
set(view_out ${PROJECT_BINARY_DIR}/test-view)
function(pointguard_view_browser_test name run_dir)
  cmake_parse_arguments(ARG "" "MAX_LOAD_MS" "RUN" ${ARGN})
  add_test(NAME view.${name}_run COMMAND $<TARGET_FILE:pointguard> ${ARG_RUN} --out ${run_dir}
           WORKING_DIRECTORY ${PROJECT_BINARY_DIR})
  add_test(NAME view.${name}_page COMMAND $<TARGET_FILE:pointguard> view ${run_dir})
  add_test(NAME view.${name}_browser
           COMMAND ${POINTGUARD_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/view_browser_test.mjs --chromium ${POINTGUARD_CHROMIUM}
                   --run ${run_dir} --max-load-ms ${ARG_MAX_LOAD_MS} --screenshot ${run_dir}/screenshot.png)
  set_tests_properties(view.${name}_run PROPERTIES FIXTURES_SETUP view_${name}_run ENVIRONMENT "${POINTGUARD_TEST_ENV}")
  # The page resolves the run's model file as the run did: the same environment, wherever the
  # build tree is (it need not sit inside the source tree).
  set_tests_properties(view.${name}_page PROPERTIES FIXTURES_REQUIRED view_${name}_run FIXTURES_SETUP view_${name}_page
                       PASS_REGULAR_EXPRESSION "view.html" ENVIRONMENT "${POINTGUARD_TEST_ENV}")
  set_tests_properties(view.${name}_browser PROPERTIES FIXTURES_REQUIRED view_${name}_page TIMEOUT 300
                       PASS_REGULAR_EXPRESSION "[1-9][0-9]* passed, 0 failed")
endfunction()
# The hand pressed against the body (red and yellow zones).
pointguard_view_browser_test(target_inside_body ${view_out}/target_inside_body
  RUN scenario target_inside_body MAX_LOAD_MS 0)
# 60 s at 200 Hz (12,000 ticks): the same checks on a long page, which prints its load time. The
# time is reported, not asserted (timings are not unit tests here; docs/viewer.md has the figure).
pointguard_view_browser_test(minute ${view_out}/minute
  RUN scenario ${CMAKE_CURRENT_SOURCE_DIR}/data/minute.yaml MAX_LOAD_MS 0)

pointguard_add_cli_test(view_needs_a_run COMMAND view ${PROJECT_BINARY_DIR}/no-such-run
  WILL_FAIL)
pointguard_add_cli_test(view_says_what_is_missing COMMAND view ${PROJECT_BINARY_DIR}/no-such-run
  PASS_REGEX "no-such-run/log.csv: does not exist")
