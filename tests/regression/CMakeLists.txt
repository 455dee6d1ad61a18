# Replay regression: golden runs that `pointguard replay --check` must reproduce bit for bit.
# Each golden is a short recorded run (log.csv + summary.json) in golden/<name>/; the dataset
# run's dataset is generated here at test time (the generator is deterministic), not committed.
# Regenerate every golden with: tools/regenerate-goldens.sh [BUILD_DIR]   (then review the diff)
set(POINTGUARD_GOLDEN ${CMAKE_CURRENT_SOURCE_DIR}/golden)

pointguard_add_cli_test(regression_generate_dataset
  COMMAND generate static --out regression/dataset-static --duration 2)
set_tests_properties(cli.regression_generate_dataset PROPERTIES FIXTURES_SETUP regression_dataset)

pointguard_add_cli_test(regression_dataset
  COMMAND replay ${POINTGUARD_GOLDEN}/dataset --check --out regression/replay-dataset
  PASS_REGEX "replay check passed")
set_tests_properties(cli.regression_dataset PROPERTIES FIXTURES_REQUIRED regression_dataset)

pointguard_add_cli_test(regression_sim_occlusion
  COMMAND replay ${POINTGUARD_GOLDEN}/sim_occlusion --check --out regression/replay-sim-occlusion
  PASS_REGEX "replay check passed")

pointguard_add_cli_test(regression_walking
  COMMAND replay ${POINTGUARD_GOLDEN}/walking --check --out regression/replay-walking
  PASS_REGEX "replay check passed")
