# Unit, property and golden tests of datasets/: every *_test.cpp here goes into one binary.
file(GLOB POINTGUARD_DATASETS_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
if(POINTGUARD_DATASETS_TESTS)
  pointguard_add_gtest(datasets_tests SOURCES ${POINTGUARD_DATASETS_TESTS} LIBS pointguard::datasets GTest::gmock)
endif()
# `pointguard generate`: its help names every scenario; a tiny run writes and reports frames;
# an unknown scenario is a usage error.
pointguard_add_cli_test(generate_help COMMAND generate --help PASS_REGEX "random_walk")
pointguard_add_cli_test(generate_tiny COMMAND generate static --out generate_tiny --duration 0.2 --width 160 --height 120
                        PASS_REGEX "2 stereo frames")
pointguard_add_cli_test(generate_unknown_scenario COMMAND generate spiral --out generate_unknown WILL_FAIL)
# A background photo the user names must exist (only the default one may fall back to a
# procedural wall); nothing is written.
pointguard_add_cli_test(generate_missing_background_fails COMMAND generate arc --duration 0.3
  --out generate_missing_background --background no-such-photo.jpg WILL_FAIL)
pointguard_add_cli_test(generate_missing_background_message COMMAND generate arc --duration 0.3
  --out generate_missing_background --background no-such-photo.jpg
  PASS_REGEX "--background: 'no-such-photo.jpg': no such file")
