# Unit, property and golden tests of app/, and the tests that need several layers at once
# (perception on robot_sim's rendered images, generate's round trips): one binary.
file(GLOB POINTGUARD_APP_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
if(POINTGUARD_APP_TESTS)
  pointguard_add_gtest(app_tests SOURCES ${POINTGUARD_APP_TESTS} LIBS pointguard::app GTest::gmock ALLOCATION_COUNTER
                       PCH <Eigen/Core> <Eigen/Geometry> <opencv2/core.hpp> <nlohmann/json.hpp>)
endif()
add_subdirectory(view)  # the viewer: visualisation topics, URDF, view.html in a browser

# DDS: the monitor subscribes on loopback for a bounded time and prints its final report.
pointguard_add_cli_test(dds_monitor_bounded COMMAND monitor --duration 0.5 --interval 0.25 --domain 231
  PASS_REGEX "total rt/joint_states +samples=0")

# Runtime: replay comparison and plots from the command line, on tests/app/data/runtime_replay.
set(POINTGUARD_REPLAY_DATA ${PROJECT_SOURCE_DIR}/tests/app/data/runtime_replay)
pointguard_add_cli_test(replay_against_equal COMMAND replay ${POINTGUARD_REPLAY_DATA}/run --check
  --against ${POINTGUARD_REPLAY_DATA}/run/log.csv PASS_REGEX "replay check passed: .*equal: 40 rows bit for bit")
pointguard_add_cli_test(replay_against_one_ulp_differs COMMAND replay ${POINTGUARD_REPLAY_DATA}/run
  --check --against ${POINTGUARD_REPLAY_DATA}/changed_log.csv WILL_FAIL)
pointguard_add_cli_test(replay_unknown_kind_fails COMMAND replay ${POINTGUARD_REPLAY_DATA}/run --check
  --out ${PROJECT_BINARY_DIR}/cli-replay WILL_FAIL)
pointguard_add_cli_test(plot_fig7 COMMAND plot ${POINTGUARD_REPLAY_DATA}/run
  --out ${PROJECT_BINARY_DIR}/cli-plot/fig7.png PASS_REGEX "cli-plot/fig7.png")
pointguard_add_cli_test(plot_missing_run_fails COMMAND plot ${PROJECT_BINARY_DIR}/no-such-run WILL_FAIL)
# The deployment's nodes: a bounded control node on loopback, and a perception node that
# refuses a dataset that is not there.
pointguard_add_cli_test(dds_control_node_bounded COMMAND control-node --duration 0.5 --domain 230
  --model ${PROJECT_SOURCE_DIR}/robot_sim/models/humanoid.yaml
  PASS_REGEX "control-node: ticks=[1-9][0-9]* .*invalid_steps=0")
pointguard_add_cli_test(dds_perception_node_needs_a_dataset COMMAND perception-node
  --dataset ${PROJECT_BINARY_DIR}/no-such-dataset --domain 230 WILL_FAIL)
# The control node's loop diagnostics and its lost-target policy flag; a perception node
# needs exactly one source.
pointguard_add_cli_test(dds_control_node_reports_its_loop COMMAND control-node --duration 0.5 --domain 229
  --lost-target return_to_rest --model ${PROJECT_SOURCE_DIR}/robot_sim/models/humanoid.yaml
  PASS_REGEX "lateness_p99=[0-9.]+ us.*control-node: realtime SCHED_FIFO 80: .*mlockall: .*control-node: lost_policy=return_to_rest")
pointguard_add_cli_test(dds_control_node_rejects_an_unknown_policy COMMAND control-node --lost-target wander
  --duration 0.1 --domain 229 WILL_FAIL)
pointguard_add_cli_test(dds_perception_node_needs_one_source COMMAND perception-node --domain 229 WILL_FAIL)
# A fixed rig (a dataset's calibration): the gaze capsules start at its cameras, not the head.
pointguard_add_cli_test(dds_control_node_fixed_rig COMMAND control-node --duration 0.3 --domain 228
  --calibration ${PROJECT_SOURCE_DIR}/tests/data/euroc_mh01 --occlusion-avoidance on
  --model ${PROJECT_SOURCE_DIR}/robot_sim/models/humanoid.yaml
  PASS_REGEX "fixed rig .*euroc_mh01: gaze capsules start at its cameras' midpoint \\(-0.021, -0.010, 0.009\\) m in B.*control-node: ticks=[1-9][0-9]* .*invalid_steps=0")
pointguard_add_cli_test(dds_control_node_fixed_rig_must_exist COMMAND control-node --duration 0.1 --domain 228
  --calibration ${PROJECT_BINARY_DIR}/no-such-rig WILL_FAIL)
pointguard_add_cli_test(dds_control_node_head_or_fixed_rig COMMAND control-node --duration 0.1 --domain 228
  --head-cameras --calibration ${PROJECT_SOURCE_DIR}/tests/data/euroc_mh01 WILL_FAIL)
pointguard_add_cli_test(dds_control_node_head_cameras COMMAND control-node --duration 0.3 --domain 229
  --head-cameras --occlusion-avoidance on --model ${PROJECT_SOURCE_DIR}/robot_sim/models/humanoid.yaml
  PASS_REGEX "control-node: ticks=[1-9][0-9]* .*invalid_steps=0")

# The reaching benchmark from the command line: a small run of every mode, and bad options.
pointguard_add_cli_test(reach_small_run COMMAND reach --goals 2 --seed 5 --mode all --out ${PROJECT_BINARY_DIR}/test-out/reach
  PASS_REGEX "multi-pair: success .*paper: success .*qp: success .*trials.csv")
pointguard_add_cli_test(reach_unknown_mode_fails COMMAND reach --goals 2 --mode fastest --out ${PROJECT_BINARY_DIR}/test-out/reach-bad
  WILL_FAIL)
pointguard_add_cli_test(reach_unknown_mode_message COMMAND reach --goals 2 --mode fastest --out ${PROJECT_BINARY_DIR}/test-out/reach-bad
  PASS_REGEX "--mode: 'fastest' is not 'paper', 'multi-pair', 'qp' or 'all'")
pointguard_add_cli_test(reach_zero_goals_fails COMMAND reach --goals 0 --out ${PROJECT_BINARY_DIR}/test-out/reach-bad WILL_FAIL)
